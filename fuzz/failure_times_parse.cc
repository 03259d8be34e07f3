// libFuzzer target: the failure-times reader (tools/fuzz failure_times_parse), what `hedge
// simulate --failure-times FILE.csv` reads. The bytes are the CSV of a fixed three-robot
// scenario (robots r1, r2, r3). hedge::ParseFailureTimes must either return the times or throw
// FailureTimesError with 1 to 20 one-line problems each naming the source, and nothing else.
// What it returns is one time per robot and trial, each > 0 or +infinity, and
// FailureTimesCsv writes it back to the same times bit for bit.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "fuzz_support.h"
#include "hedge/io/failure_times.h"
#include "hedge/io/scenario_file.h"

namespace {

constexpr std::string_view kScenario = R"(name: fuzz-failure-times
checkpoints: [2.0, 4.0]
robots:
  - {name: r1, start: [0.0, 0.0], failure_rate: 0.1}
  - {name: r2, start: [5.0, 0.0], failure_rate: 0.1}
  - {name: r3, start: [0.0, 5.0], failure_rate: 0.1}
destinations:
  - {name: d1, position: [10.0, 0.0], reward: 20.0}
)";

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using hedge::fuzz::Require;
  static const hedge::Scenario scenario = hedge::ParseScenario(kScenario, "scenario");
  const std::string_view csv(reinterpret_cast<const char*>(data), size);
  std::vector<std::vector<double>> times;
  try {
    times = hedge::ParseFailureTimes(csv, scenario, "fuzz.csv");
  } catch (const hedge::FailureTimesError& e) {
    Require(!e.problems().empty() && e.problems().size() <= 20,
            "FailureTimesError with no or more than 20 problems");
    for (const std::string& problem : e.problems()) {
      hedge::fuzz::RequireOneLine(problem, "a problem");
      Require(problem.starts_with("fuzz.csv:"), "a problem not naming the source: " + problem);
    }
    return 0;
  }
  // Any other exception escapes: libFuzzer reports it as a crash, with the input.
  Require(!times.empty(), "no trial accepted");
  for (const std::vector<double>& trial : times) {
    Require(static_cast<int>(trial.size()) == scenario.num_robots(), "not one time per robot");
    for (double t : trial) {
      Require(!std::isnan(t) && t > 0.0, "a time that is not > 0 or +infinity");
    }
  }
  const auto reread = hedge::ParseFailureTimes(hedge::FailureTimesCsv(scenario, times), scenario);
  Require(reread.size() == times.size(), "the written CSV reads back to other trials");
  for (std::size_t t = 0; t < times.size(); ++t) {
    for (std::size_t r = 0; r < times[t].size(); ++r) {
      Require(reread[t][r] == times[t][r] || (std::isinf(reread[t][r]) && std::isinf(times[t][r])),
              "the written CSV reads back to other times");
    }
  }
  return 0;
}

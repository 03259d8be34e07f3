// libFuzzer target: the scenario loader alone (tools/fuzz scenario_parse). Arbitrary bytes go
// to hedge::ParseScenario; it must either return a scenario that passes Scenario::IsValid or
// throw ScenarioError with one non-empty line per problem, and nothing else. Nothing is
// planned, so it runs thousands of inputs a second (scenario_deep plans what this accepts).
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "fuzz_support.h"
#include "hedge/io/scenario_file.h"
#include "hedge/scenario.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using hedge::fuzz::Require;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  hedge::Scenario scenario;
  try {
    scenario = hedge::ParseScenario(text, "fuzz");
  } catch (const hedge::ScenarioError& e) {
    Require(!e.problems().empty(), "ScenarioError without a problem");
    for (const std::string& problem : e.problems()) {
      hedge::fuzz::RequireOneLine(problem, "a problem");
    }
    return 0;
  }
  // Any other exception escapes: libFuzzer reports it as a crash, with the input.
  std::string why;
  Require(scenario.IsValid(&why), "ParseScenario returned an invalid scenario: " + why);
  return 0;
}

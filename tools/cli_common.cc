#include "cli_common.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iomanip>
#include <iostream>
#include <stdexcept>

#include <fmt/format.h>
#include <unistd.h>

#include "hedge/io/failure_times.h"

namespace hedge::cli {

int Guarded(const std::string& file, const std::function<int()>& body) {
  const std::string shown = file == kStandardInput ? std::string(kStandardInputName) : file;
  // Every message names the input, once: the loaders name it already in some.
  const auto print = [&](std::string_view problem) {
    const bool named = !shown.empty() && problem.starts_with(shown + ":");
    if (named || shown.empty()) {
      fmt::print(stderr, "error: {}\n", problem);
    } else {
      fmt::print(stderr, "error: {}: {}\n", shown, problem);
    }
  };
  try {
    return body();
  } catch (const ScenarioError& e) {
    for (const std::string& problem : e.problems()) print(problem);
  } catch (const FailureTimesError& e) {
    // Each problem names the failure-times file and its line.
    for (const std::string& problem : e.problems()) fmt::print(stderr, "error: {}\n", problem);
  } catch (const PlanFileError& e) {
    // Names the plan file itself.
    fmt::print(stderr, "error: {}\n", e.what());
  } catch (const std::exception& e) {
    print(e.what());
  }
  return kExitInvalidScenario;
}

int MissingScenario(std::string_view command) {
  fmt::print(stderr,
             "error: hedge {}: give a scenario FILE or --plan PLAN.json (one of them)\n"
             "Run with --help for more information.\n",
             command);
  return kExitUsage;
}

std::string RobotNames(const Scenario& scenario, RobotSet set) {
  std::string names;
  for (int i = 0; i < scenario.num_robots(); ++i) {
    if (!Contains(set, i)) continue;
    if (!names.empty()) names += ' ';
    names += scenario.robots[i].name;
  }
  return names.empty() ? "-" : names;
}

void PrintJson(const nlohmann::json& json) {
  std::cout << std::setw(2) << json << '\n';
  FlushStandardOutput();
}

void FlushStandardOutput() {
  std::cout.flush();
  // ferror too: a large fwrite that already failed mid-way leaves nothing for fflush to fail on.
  if (!std::cout || std::fflush(stdout) != 0 || std::ferror(stdout)) {
    throw std::runtime_error(fmt::format("cannot write standard output: {}", std::strerror(errno)));
  }
}

CLI::Validator WholeNumber() {
  return CLI::Validator(
      [](std::string& text) {
        char* end = nullptr;
        errno = 0;
        const double value = std::strtod(text.c_str(), &end);
        // 2^63: beyond it no integer option can hold the value anyway.
        const bool whole = !text.empty() && end == text.c_str() + text.size() && errno == 0 &&
                           std::isfinite(value) && value == std::floor(value) &&
                           std::abs(value) < 9.2e18;
        if (whole) text = fmt::format("{:.0f}", value);
        return std::string();
      },
      "", "WHOLE_NUMBER");
}

}  // namespace hedge::cli

#include "cli_common.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <iomanip>
#include <iostream>
#include <stdexcept>

#include <fmt/format.h>

namespace hedge::cli {

int Guarded(const std::string& file, const std::function<int()>& body) {
  try {
    return body();
  } catch (const ScenarioError& e) {
    for (const std::string& problem : e.problems()) fmt::print(stderr, "error: {}\n", problem);
  } catch (const std::exception& e) {
    fmt::print(stderr, "error: {}: {}\n", file, e.what());
  }
  return kExitInvalidScenario;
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
  if (!std::cout || std::fflush(stdout) != 0) {
    throw std::runtime_error(fmt::format("cannot write standard output: {}", std::strerror(errno)));
  }
}

}  // namespace hedge::cli

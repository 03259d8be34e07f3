// Writes issue 19's field trial (bench/field_trial.h) as a scenario file, so that the CLI and
// Python measurements of docs/benchmarks.md run the benchmarks' teams:
//   build/bench/field_trial_scenario 20 3 > field-n20-k3.yaml
#include <fmt/format.h>

#include <cstdio>
#include <cstdlib>
#include <exception>

#include "field_trial.h"
#include "hedge/io/scenario_file.h"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fputs("usage: field_trial_scenario ROBOTS CHECKPOINTS\n", stderr);
    return 2;
  }
  try {
    const long n = std::strtol(argv[1], nullptr, 10), k = std::strtol(argv[2], nullptr, 10);
    if (n < 1 || k < 1 || n > 1000 || k > 1000) {
      fmt::print(stderr, "field_trial_scenario: ROBOTS and CHECKPOINTS must be 1-1000\n");
      return 2;
    }
    fmt::print("{}", hedge::ScenarioToYaml(
                         hedge::bench::FieldTrial(static_cast<int>(n), static_cast<int>(k))));
  } catch (const std::exception& e) {
    fmt::print(stderr, "field_trial_scenario: {}\n", e.what());
    return 1;
  }
  return 0;
}

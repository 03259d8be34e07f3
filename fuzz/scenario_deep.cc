// libFuzzer target: what the scenario loader accepts, planned, evaluated, simulated and drawn
// (tools/fuzz scenario_deep). Scenarios small enough to plan in milliseconds (n, m, k <= 3)
// are planned with a reduced budget and the plan must pass hedge::fuzz::CheckPlan; refusals
// are scenario_parse's business and only checked to be ScenarioErrors here.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "fuzz_support.h"
#include "hedge/io/scenario_file.h"
#include "hedge/planner.h"
#include "hedge/scenario.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  hedge::Scenario scenario;
  try {
    scenario = hedge::ParseScenario(text, "fuzz");
  } catch (const hedge::ScenarioError&) {
    return 0;
  }
  if (!hedge::fuzz::SmallEnough(scenario)) return 0;
  hedge::fuzz::CheckPlan(hedge::Planner(hedge::fuzz::SmallBudget()).Solve(scenario));
  return 0;
}

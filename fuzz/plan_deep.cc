// libFuzzer target: what the plan reader accepts, re-evaluated, simulated, drawn and written
// back (tools/fuzz plan_deep). Plans of small scenarios (n, m, k <= 3) must pass
// hedge::fuzz::CheckPlan, and ToJson of the plan read back must give the same expected reward
// to the last bit (the document is at full precision).
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "fuzz_support.h"
#include "hedge/io/json.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using hedge::fuzz::Require;
  hedge::Plan plan;
  try {
    plan = hedge::ReadPlanJsonText(std::string_view(reinterpret_cast<const char*>(data), size));
  } catch (const hedge::PlanFileError&) {
    return 0;
  }
  if (!hedge::fuzz::SmallEnough(plan.scenario)) return 0;
  hedge::fuzz::CheckPlan(plan);
  const hedge::Plan again = hedge::ReadPlanJson(hedge::ToJson(plan));
  Require(again.evaluation.expected_reward == plan.evaluation.expected_reward,
          "the plan written and read back has a different expected reward");
  Require(again.policy.waypoints == plan.policy.waypoints,
          "the plan written and read back has different waypoints");
  return 0;
}

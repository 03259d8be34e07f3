// libFuzzer target: the plan reader (tools/fuzz plan_parse). Arbitrary bytes go to
// hedge::ReadPlanJsonText, what hedge::ReadPlanJsonFile reads a file with: it must either
// return a plan or throw PlanFileError with a one-line message naming where in the document
// ("nodes[3].waypoints.r1 = ...", "input: missing", "expected_reward in file = ..."), and
// nothing else. Accepted plans are only checked to be what their documents say; plan_deep
// simulates and draws them.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "fuzz_support.h"
#include "hedge/io/json.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using hedge::fuzz::Require;
  hedge::Plan plan;
  try {
    plan = hedge::ReadPlanJsonText(std::string_view(reinterpret_cast<const char*>(data), size));
  } catch (const hedge::PlanFileError& e) {
    hedge::fuzz::RequireOneLine(e.what(), "a PlanFileError");
    return 0;
  }
  // Any other exception escapes: libFuzzer reports it as a crash, with the input.
  std::string why;
  Require(plan.scenario.IsValid(&why), "ReadPlanJson returned an invalid scenario: " + why);
  Require(plan.policy.num_robots == plan.scenario.num_robots(),
          "the policy's robots are not the scenario's");
  return 0;
}

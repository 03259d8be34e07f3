// libFuzzer target: the plan reader (tools/fuzz plan_parse). Arbitrary bytes are parsed as
// JSON, as hedge::ReadPlanJsonFile does, and given to hedge::ReadPlanJson: it must either
// return a plan or throw PlanFileError with a one-line message naming where in the document
// ("nodes[3].waypoints.r1 = ...", "input: missing", "expected_reward in file = ..."), and
// nothing else. Accepted plans are only checked to be what their documents say; plan_deep
// simulates and draws them.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "fuzz_support.h"
#include "hedge/io/json.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using hedge::fuzz::Require;
  nlohmann::json document;
  try {
    document = nlohmann::json::parse(data, data + size);
  } catch (const nlohmann::json::parse_error& e) {
    // ReadPlanJsonFile's "not JSON: " message.
    hedge::fuzz::RequireOneLine(e.what(), "a JSON parse error");
    return 0;
  }
  hedge::Plan plan;
  try {
    plan = hedge::ReadPlanJson(document);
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

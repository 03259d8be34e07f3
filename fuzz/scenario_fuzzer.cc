// libFuzzer target over the scenario loader and a small budgeted plan (issue 7). Run it with
// tools/fuzz. Arbitrary bytes go to hedge::ParseScenario; it must either return a scenario
// that passes Scenario::IsValid or throw ScenarioError with one non-empty line per problem,
// and nothing else. Scenarios small enough to plan in milliseconds (n, m, k <= 3) are then
// planned with a reduced budget and the plan is checked: drivable, finite, consistent with a
// fresh evaluation, and below the obvious upper bound. A violation aborts, which libFuzzer
// reports with the input that caused it.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "hedge/evaluate.h"
#include "hedge/io/scenario_file.h"
#include "hedge/planner.h"
#include "hedge/policy.h"
#include "hedge/scenario.h"

namespace {

[[noreturn]] void Fail(const std::string& what) {
  std::fprintf(stderr, "scenario_fuzzer: %s\n", what.c_str());
  std::abort();
}

void Require(bool ok, const std::string& what) {
  if (!ok) Fail(what);
}

constexpr int kMaxPlannedSize = 3;

// Options that may come and go as the planner grows: reduced when this build has them.
template <typename Options>
void ReduceOptionalSearches(Options& options) {
  if constexpr (requires { options.max_subtree_passes; }) options.max_subtree_passes = 0;
}

// Each planned input must take milliseconds, so that the fuzzer spends its time on inputs.
hedge::Planner::Options SmallBudget() {
  hedge::Planner::Options options;
  options.max_enumerated_choices = 16;
  options.max_starts = 2;
  options.max_alternations = 3;
  options.max_finish_passes = 1;
  options.max_lbfgs_iterations = 30;
  ReduceOptionalSearches(options);
  return options;
}

// No plan can earn more than the sum of the min(n, m) largest positive rewards.
double UpperBound(const hedge::Scenario& s) {
  std::vector<double> rewards;
  for (const hedge::Destination& d : s.destinations) rewards.push_back(std::max(0.0, d.reward));
  std::sort(rewards.rbegin(), rewards.rend());
  rewards.resize(std::min<std::size_t>(rewards.size(), s.robots.size()));
  double total = 0.0;
  for (double r : rewards) total += r;
  return total;
}

// Largest coordinate magnitude: waypoints are rounded to its ulp, so reachability is checked
// to a tolerance relative to it.
double Scale(const hedge::Scenario& s) {
  double scale = 1.0;
  for (const hedge::Robot& r : s.robots) scale = std::max(scale, r.start.cwiseAbs().maxCoeff());
  for (const hedge::Destination& d : s.destinations) {
    scale = std::max(scale, d.position.cwiseAbs().maxCoeff());
  }
  return scale;
}

void CheckPlan(const hedge::Scenario& scenario) {
  const hedge::Plan plan = hedge::Planner(SmallBudget()).Solve(scenario);
  const double value = plan.evaluation.expected_reward;
  Require(std::isfinite(value), "expected reward is not finite");
  const double bound = UpperBound(scenario);
  Require(value <= bound + 1e-9 * std::max(1.0, std::abs(bound)),
          "expected reward " + std::to_string(value) + " above the upper bound " +
              std::to_string(bound));
  const std::vector<std::string> unreachable =
      hedge::CheckReachable(scenario, plan.tree, plan.policy, 1e-9 * Scale(scenario));
  Require(unreachable.empty(), unreachable.empty() ? "" : unreachable.front());
  const hedge::Evaluation again = hedge::Evaluate(plan.scenario, plan.tree, plan.policy);
  Require(std::abs(again.expected_reward - value) <= 1e-9 * std::max(1.0, std::abs(value)),
          "re-evaluating the plan gives a different expected reward");
  double total = 0.0;
  for (const auto* list : {&again.outcomes, &again.finishes}) {
    for (const hedge::Outcome& outcome : *list) {
      Require(outcome.probability >= 0.0 && outcome.probability <= 1.0,
              "outcome probability outside [0, 1]");
      Require(std::isfinite(outcome.contribution), "outcome contribution is not finite");
      total += outcome.contribution;
      for (const hedge::Route& route : outcome.routes) {
        Require(std::isfinite(route.arrival) && std::isfinite(route.reward),
                "route arrival or reward is not finite");
        Require(route.completion_probability >= 0.0 && route.completion_probability <= 1.0,
                "completion probability outside [0, 1]");
      }
    }
  }
  Require(std::abs(total - value) <= 1e-9 * std::max(1.0, std::abs(total)),
          "outcome contributions do not add up to the expected reward");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  hedge::Scenario scenario;
  try {
    scenario = hedge::ParseScenario(text, "fuzz");
  } catch (const hedge::ScenarioError& e) {
    Require(!e.problems().empty(), "ScenarioError without a problem");
    for (const std::string& problem : e.problems()) {
      Require(!problem.empty() && problem.find('\n') == std::string::npos,
              "a problem is empty or spans several lines: " + problem);
    }
    return 0;
  }
  // Any other exception escapes: libFuzzer reports it as a crash, with the input.
  std::string why;
  Require(scenario.IsValid(&why), "ParseScenario returned an invalid scenario: " + why);
  if (scenario.num_robots() > kMaxPlannedSize || scenario.num_destinations() > kMaxPlannedSize ||
      scenario.num_checkpoints() > kMaxPlannedSize) {
    return 0;
  }
  CheckPlan(scenario);
  return 0;
}

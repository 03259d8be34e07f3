// Planner::Estimate: the expected solve time from the tree's size, before building it.
#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "hedge/io/names.h"
#include "hedge/planner.h"
#include "model/scenario_rules.h"

namespace hedge {
namespace {

// The cost model: seconds = kSecondsPerUnit x nodes^kNodesExponent x robots^kRobotsExponent,
// a least-squares fit in logs on eleven measured full solves of bench/'s ManyRobots family (7-14
// robots x 1 checkpoint, 8 and 10 x 2, 6 x 3, 6 x 4, 5 x 5, 3 x 40), their CPU seconds on the
// 2-core development machine (docs/benchmarks.md, "Time estimate"; refitted when the solver got
// faster); every one within a factor of 2.5. Since the search's cost follows the tree (issue 20),
// the robots' exponent is negative: at the same size, more robots means fewer checkpoints, hence
// fewer decision nodes.
constexpr double kSecondsPerUnit = 0.0209;
constexpr double kNodesExponent = 0.569;
constexpr double kRobotsExponent = -0.238;

}  // namespace

SolveEstimate Planner::Estimate(const Scenario& scenario) const {
  internal::ThrowIfInvalid(scenario);
  const int n = scenario.num_robots();
  const int m = scenario.num_destinations();
  const int k = scenario.num_checkpoints();
  SolveEstimate estimate;
  estimate.tree = EstimateTreeSize(n, k);
  estimate.within_limits = options_.tree.IsValid(n, k, nullptr);
  estimate.work = estimate.tree.decision_nodes == 0
                      ? 0.0
                      : std::pow(static_cast<double>(estimate.tree.nodes), kNodesExponent) *
                            std::pow(static_cast<double>(n), kRobotsExponent);
  estimate.seconds_per_unit = kSecondsPerUnit;
  estimate.seconds = estimate.work * kSecondsPerUnit;
  estimate.basis = fmt::format(
      "{}, {}, {}: {}, {}; model "
      "{:.3g} s x nodes^{:.3g} x robots^{:.3g}, fitted on measured solves (docs/benchmarks.md)",
      Counted(n, "robot"), Counted(m, "destination"), Counted(k, "checkpoint"),
      Counted(estimate.tree.nodes, "tree node"),
      Counted(estimate.tree.decision_nodes, "decision node"), kSecondsPerUnit, kNodesExponent,
      kRobotsExponent);
  return estimate;
}

}  // namespace hedge

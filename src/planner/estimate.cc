// Planner::Estimate: the expected solve time from the tree's size, before building it.
#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "hedge/io/names.h"
#include "hedge/planner.h"
#include "model/scenario_rules.h"

namespace hedge {
namespace {

// The cost model: seconds = seconds per unit x nodes^a x robots^b, least-squares fits in logs
// on measured solves of this 2-core development machine (docs/benchmarks.md, "Time estimate",
// which says how to refit them). Teams of three or more: bench/'s ManyRobots family (7-14
// robots x 1 checkpoint, 8 and 10 x 2, 6 x 3, 6 x 4, 5 x 5, 3 x 40), CPU seconds, every one
// within a factor of 2. Since the search's cost follows the tree (issue 20), the robots'
// exponent is negative: at the same size, more robots means fewer checkpoints, hence fewer
// decision nodes. Two robots plan from coarser levels (their cost grows as the square root of
// the tree) and are fitted apart, on 110 random and Figure 14 missions of 1-1,024 checkpoints:
// their finish-order searches spread them more (90% within a factor of 2.6, the worst 15).
struct CostModel {
  double seconds_per_unit;
  double nodes_exponent;
  double robots_exponent;
};
constexpr CostModel kTeamModel = {0.0241, 0.602, -0.725};
constexpr CostModel kTwoRobotModel = {0.00125, 0.474, 0.0};

}  // namespace

SolveEstimate Planner::Estimate(const Scenario& scenario) const {
  internal::ThrowIfInvalid(scenario);
  const int n = scenario.num_robots();
  const int m = scenario.num_destinations();
  const int k = scenario.num_checkpoints();
  SolveEstimate estimate;
  estimate.tree = EstimateTreeSize(n, k);
  estimate.within_limits = options_.tree.IsValid(n, k, nullptr);
  const CostModel& model = n == 2 ? kTwoRobotModel : kTeamModel;
  estimate.work = estimate.tree.decision_nodes == 0
                      ? 0.0
                      : std::pow(static_cast<double>(estimate.tree.nodes), model.nodes_exponent) *
                            std::pow(static_cast<double>(n), model.robots_exponent);
  estimate.seconds_per_unit = model.seconds_per_unit;
  estimate.seconds = estimate.work * model.seconds_per_unit;
  estimate.basis = fmt::format(
      "{}, {}, {}: {}, {}; model "
      "{:.3g} s x nodes^{:.3g} x robots^{:.3g}, fitted on measured solves {} (docs/benchmarks.md)",
      Counted(n, "robot"), Counted(m, "destination"), Counted(k, "checkpoint"),
      Counted(estimate.tree.nodes, "tree node"),
      Counted(estimate.tree.decision_nodes, "decision node"), model.seconds_per_unit,
      model.nodes_exponent, model.robots_exponent, n == 2 ? "of two robots" : "of larger teams");
  return estimate;
}

}  // namespace hedge

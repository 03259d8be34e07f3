// Planner::Estimate: the expected solve time from the tree's size, before building it.
#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "hedge/planner.h"
#include "model/scenario_rules.h"
#include "planner/starts.h"

namespace hedge {
namespace {

// Seconds per work unit (one continuous solve's pass over one tree node), fitted on the
// calibration set of docs/benchmarks.md ("Time estimate").
constexpr double kSecondsPerUnit = 2e-7;
// Alternation rounds per start, on average over the calibration set.
constexpr double kRoundsPerStart = 4.0;

}  // namespace

SolveEstimate Planner::Estimate(const Scenario& scenario) const {
  internal::ThrowIfInvalid(scenario);
  const int n = scenario.num_robots();
  const int m = scenario.num_destinations();
  const int k = scenario.num_checkpoints();
  SolveEstimate estimate;
  estimate.tree = EstimateTreeSize(n, k);
  estimate.within_limits = options_.tree.IsValid(n, k, nullptr);
  // Starts, each alternated: every robot's solve per round, times its enumerated lone choices.
  const double starts =
      1.0 + static_cast<double>(internal::CountCandidateAssignments(n, m, options_.max_starts));
  const double choices = std::min<double>(static_cast<double>(options_.max_enumerated_choices),
                                          std::pow(std::max(1, m), std::min(k, 8)));
  const double solves = estimate.tree.decision_nodes == 0 ? 0.0 : starts * kRoundsPerStart * n * choices;
  estimate.work = solves * static_cast<double>(estimate.tree.nodes);
  estimate.seconds_per_unit = kSecondsPerUnit;
  estimate.seconds = estimate.work * kSecondsPerUnit;
  estimate.basis = fmt::format(
      "{} robots, {} destinations, {} checkpoints: {} tree nodes ({} decision nodes); about {:.3g} "
      "continuous solves x {} nodes at {:.2g} s per solve-node (docs/benchmarks.md)",
      n, m, k, estimate.tree.nodes, estimate.tree.decision_nodes, solves, estimate.tree.nodes,
      kSecondsPerUnit);
  return estimate;
}

}  // namespace hedge

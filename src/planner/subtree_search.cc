#include "planner/searches.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "model/evaluate_internal.h"
#include "hedge/baselines.h"
#include "planner/alternation.h"
#include "planner/parallel.h"
#include "planner/starts.h"

namespace hedge::internal {

constexpr double kMinSubtreeGain = 1e-8;  // relative

double SearchSubtrees(const Scenario& scenario, const Planner::Options& options, PolicyTree* pt,
                      double value, SolveStats* stats, int* rounds) {
  const int n = scenario.num_robots();
  const BeliefTree& tree = pt->tree;
  std::vector<Eigen::Vector2d> positions(n, Eigen::Vector2d::Zero());
  // A restart only needs to find which choices win; alternation without enumeration does that
  // cheaply, and the final alternation over the whole tree polishes.
  Planner::Options quick = options;
  quick.max_enumerated_choices = 1;
  quick.max_alternations = std::min(options.max_alternations, 4);
  quick.function_tolerance = std::max(options.function_tolerance, 1e-9);
  quick.gradient_tolerance = std::max(options.gradient_tolerance, 1e-8);
  for (int pass = 0; pass < options.max_subtree_passes; ++pass) {
    bool improved = false;
    for (int id : tree.decision_nodes()) {
      if (stats->OutOfTime()) return value;
      const BeliefNode& node = tree.node(id);
      if (node.parent < 0 || node.probability <= 0.0) continue;
      for (int i = 0; i < n; ++i) {
        if (Contains(node.alive, i)) positions[i] = PositionAt(scenario, tree, pt->policy, id, i);
      }
      const Scope scope = ScopeOf(tree, id);
      // Outside the subtree nothing changes: the whole plan's value is the rest's plus the
      // subtree's, and only the subtree is evaluated again.
      EvaluateRequest inside;
      inside.only_decision_nodes = &scope.decision_nodes;
      inside.only_outcomes = &scope.outcomes;
      const double rest = value - EvaluatePolicy(scenario, tree, pt->policy, inside);
      const std::vector<std::vector<int>> targets = CandidateAssignments(
          scenario, node.alive, positions, tree.OpenDestinations(id), options.max_subtree_starts);
      // Candidates restart from the same plan, in parallel; the best one (lowest index on ties)
      // is kept, so the result does not depend on the number of threads.
      std::vector<Policy> candidates(targets.size(), pt->policy);
      std::vector<double> values(targets.size(), -INFINITY);
      std::vector<SolveStats> candidate_stats(targets.size(), SolveStats{.deadline = stats->deadline});
      std::vector<int> candidate_rounds(targets.size(), 0);
      ParallelFor(static_cast<int>(targets.size()), ThreadCount(options.num_threads), [&](int c) {
        Policy& candidate = candidates[c];
        for (int d : scope.decision_nodes) {
          const BeliefNode& below = tree.node(d);
          for (int i = 0; i < n; ++i) {
            if (!Contains(below.alive, i) || Contains(below.finishing, i)) continue;
            DestinationSet none = ~DestinationSet{0};  // heading only: finish orders stay as they are
            candidate.waypoint(below.decision_index, i) =
                HeadFor(scenario, tree, below, i, PositionAt(scenario, tree, candidate, d, i),
                        targets[c][i], &none)
                    .waypoint;
          }
        }
        // Heading straight may leave a finish order below out of reach; such a start is
        // made drivable first (Alternate keeps its start when nothing beats it).
        if (!Repair(scenario, tree, scope, &candidate)) return;
        bool converged = false;
        values[c] = rest + Alternate(scenario, quick, &targets[c], tree, &candidate,
                                     &candidate_stats[c], &candidate_rounds[c], &converged, scope);
      });
      int best = -1;
      for (std::size_t c = 0; c < targets.size(); ++c) {
        stats->solves += candidate_stats[c].solves;
        stats->iterations += candidate_stats[c].iterations;
        *rounds += candidate_rounds[c];
        // Smaller gains are the continuous solves' tolerance, not a better choice, and would
        // only buy another pass.
        if (values[c] > value + kMinSubtreeGain * std::max(1.0, std::abs(value)) &&
            (best < 0 || values[c] > values[best])) {
          best = static_cast<int>(c);
        }
      }
      if (best >= 0) {
        value = values[best];
        pt->policy = std::move(candidates[best]);
        improved = true;
      }
    }
    if (!improved) break;
    bool converged = false;
    value = Alternate(scenario, options, nullptr, tree, &pt->policy, stats, rounds, &converged,
                      ScopeOf(tree, 0));
  }
  return value;
}

}  // namespace hedge::internal

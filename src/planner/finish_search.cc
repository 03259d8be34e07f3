#include "planner/searches.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "planner/alternation.h"

namespace hedge::internal {

double SearchFinishOrders(const Scenario& scenario, const Planner::Options& options, PolicyTree* pt,
                          double value, SolveStats* stats, int* rounds) {
  // A trial is judged with screening solves (enumerating the lone survivors' choices in every
  // trial multiplied the search's cost by up to max_enumerated_choices); the plan it keeps is
  // alternated once more with the full options at the end. On 576 random two-robot scenarios
  // (k = 1-40) the plans were the same as with full trials to 1e-9.
  const Planner::Options trial_options = ScreeningOptions(options);
  bool changed = false;
  for (int pass = 0; pass < options.max_finish_passes; ++pass) {
    bool improved = false;
    const OrdersByKey current = OrdersOf(pt->tree);
    for (int id : pt->tree.decision_nodes()) {
      if (stats->OutOfTime()) return value;
      const BeliefNode& node = pt->tree.node(id);
      if (node.probability <= 0.0) continue;
      std::vector<RobotSet> key;  // made at the node's first trial: most nodes have none
      for (int i = 0; i < scenario.num_robots() && !improved; ++i) {
        if (!Contains(node.alive, i)) continue;
        const Eigen::Vector2d x = PositionAt(scenario, pt->tree, pt->policy, id, i);
        const double radius = ReachRadius(scenario, pt->tree, id, i);
        const int now = pt->tree.FinishDestination(id, i);
        for (int d = -1; d < scenario.num_destinations() && !improved; ++d) {
          if (d == now) continue;
          if (stats->OutOfTime()) return value;
          if (d >= 0 && (Contains(node.closed, d) ||
                         (scenario.destinations[d].position - x).norm() > radius)) {
            continue;
          }
          if (key.empty()) key = KeyOf(pt->tree, id);
          OrdersByKey trial = current;
          auto& list = trial[key];
          std::erase_if(list,
                        [&](const FinishOrder& o) { return o.robot == i || o.destination == d; });
          if (d >= 0) list.push_back({i, d});
          if (list.empty()) trial.erase(key);
          PolicyTree candidate = Rebuild(scenario, options, *pt, trial);
          bool converged = false;
          const double v =
              Alternate(scenario, trial_options, nullptr, candidate.tree, &candidate.policy, stats,
                        rounds, &converged, ScopeOf(candidate.tree, 0));
          if (v > value + 1e-12 * std::max(1.0, std::abs(value))) {
            value = v;
            *pt = std::move(candidate);
            improved = changed = true;
          }
        }
      }
      if (improved) break;  // the tree changed: scan it again
    }
    if (!improved) break;
  }
  if (changed && !stats->OutOfTime()) {
    bool converged = false;
    value = Alternate(scenario, options, nullptr, pt->tree, &pt->policy, stats, rounds, &converged,
                      ScopeOf(pt->tree, 0));
  }
  return value;
}

}  // namespace hedge::internal

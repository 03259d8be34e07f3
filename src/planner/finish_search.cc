#include "planner/searches.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "planner/alternation.h"

namespace hedge::internal {

double SearchFinishOrders(const Scenario& scenario, const Planner::Options& options,
                          PolicyTree* pt, double value, SolveStats* stats, int* rounds) {
  for (int pass = 0; pass < options.max_finish_passes; ++pass) {
    bool improved = false;
    const OrdersByKey current = OrdersOf(pt->tree);
    for (int id : pt->tree.decision_nodes()) {
      if (stats->OutOfTime()) return value;
      const BeliefNode& node = pt->tree.node(id);
      if (node.probability <= 0.0) continue;
      const std::vector<RobotSet> key = KeyOf(pt->tree, id);
      for (int i = 0; i < scenario.num_robots() && !improved; ++i) {
        if (!Contains(node.alive, i)) continue;
        const Eigen::Vector2d x = PositionAt(scenario, pt->tree, pt->policy, id, i);
        const double radius = ReachRadius(scenario, pt->tree, id, i);
        const int now = pt->tree.FinishDestination(id, i);
        for (int d = -1; d < scenario.num_destinations() && !improved; ++d) {
          if (d == now) continue;
          if (d >= 0 && (Contains(node.closed, d) ||
                         (scenario.destinations[d].position - x).norm() > radius)) {
            continue;
          }
          OrdersByKey trial = current;
          auto& list = trial[key];
          std::erase_if(list, [&](const FinishOrder& o) { return o.robot == i || o.destination == d; });
          if (d >= 0) list.push_back({i, d});
          if (list.empty()) trial.erase(key);
          PolicyTree candidate = Rebuild(scenario, options, *pt, trial);
          bool converged = false;
          const double v = Alternate(scenario, options, nullptr, candidate.tree, &candidate.policy,
                                     stats, rounds, &converged, ScopeOf(candidate.tree, 0));
          if (v > value + 1e-12 * std::max(1.0, std::abs(value))) {
            value = v;
            *pt = std::move(candidate);
            improved = true;
          }
        }
      }
      if (improved) break;  // the tree changed: scan it again
    }
    if (!improved) break;
  }
  return value;
}

}  // namespace hedge::internal

#include "planner/searches.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <vector>

#include "planner/alternation.h"

namespace hedge::internal {

namespace {

// The decision node of `tree` with knowledge state `key` (KeyOf), or -1.
int NodeOfKey(const BeliefTree& tree, const std::vector<RobotSet>& key) {
  int id = 0;
  for (const RobotSet entry : key) {
    if ((id = tree.ChildWithSurvivors(id, entry)) < 0) return -1;
  }
  return tree.node(id).kind == NodeKind::kDecision ? id : -1;
}

}  // namespace

double SearchFinishOrders(const Scenario& scenario, const Planner::Options& options, PolicyTree* pt,
                          double value, SolveStats* stats, int* rounds) {
  // A trial is judged with screening solves (enumerating the lone survivors' choices in every
  // trial multiplied the search's cost by up to max_enumerated_choices); the plan it keeps is
  // alternated once more with the full options at the end. On 576 random two-robot scenarios
  // (k = 1-40) the plans were the same as with full trials to 1e-9.
  const Planner::Options trial_options = ScreeningOptions(options);
  bool changed = false;
  OrdersByKey current = OrdersOf(pt->tree);
  for (int pass = 0; pass < options.max_finish_passes; ++pass) {
    bool improved = false;
    // The tree changes under the scan (a kept trial rebuilds it), so nodes are visited by
    // position; a kept trial visits its node again, for another robot's order there.
    for (int p = 0; p < pt->tree.num_decision_nodes(); ++p) {
      if (stats->OutOfTime()) return value;
      const int id = pt->tree.decision_nodes()[p];
      const BeliefNode& node = pt->tree.node(id);
      if (node.probability <= 0.0) continue;
      // An order at the node changes only its subtree: a trial re-plans the subtree, with the
      // waypoints above held (the robots' positions at the node are then the same, so every
      // order tried stays reachable), and the plan's value is the rest's plus the subtree's.
      // Re-planning the whole tree for each trial cost (trials x tree) alternations, the plan's
      // largest part (6 robots x 4 checkpoints: 168 of 169 s); the final alternation below
      // moves the waypoints above for the orders kept.
      // With `rest`, the scope and the node's orders, made at its first trial: most have none.
      bool made = false;
      std::vector<RobotSet> key;
      Scope scope;
      std::vector<FinishOrder> here;
      std::optional<Scenario> below;  // ScenarioBelow, at the node's first deeper trial
      double rest = 0.0;
      const bool last_interval = node.checkpoint == pt->tree.num_checkpoints() - 1;
      bool kept = false;
      for (int i = 0; i < scenario.num_robots() && !kept; ++i) {
        if (!Contains(node.alive, i)) continue;
        const Eigen::Vector2d x = PositionAt(scenario, pt->tree, pt->policy, id, i);
        const double radius = ReachRadius(scenario, pt->tree, id, i);
        const int now = pt->tree.FinishDestination(id, i);
        for (int d = -1; d < scenario.num_destinations() && !kept; ++d) {
          if (d == now) continue;
          if (stats->OutOfTime()) return value;
          if (d >= 0 && (Contains(node.closed, d) ||
                         (scenario.destinations[d].position - x).norm() > radius)) {
            continue;
          }
          if (!made) {
            made = true;
            key = KeyOf(pt->tree, id);
            scope = ScopeOf(pt->tree, id);
            rest = value - ScopeValue(scenario, pt->tree, pt->policy, scope);
            here = OrdersAt(pt->tree, id);
          }
          // The trial's orders: the plan's, changed at the key and put back after the trial
          // (a copy of every order per trial was a fifth of the search). An empty list asks
          // Rebuild for no order, as no entry does.
          std::vector<FinishOrder>& list = current[key];
          const std::vector<FinishOrder> before = list;
          std::erase_if(list,
                        [&](const FinishOrder& o) { return o.robot == i || o.destination == d; });
          if (d >= 0) list.push_back({i, d});
          bool converged = false;
          if (last_interval) {
            // Its children are leaves: the orders change in place, and are put back with the
            // node's waypoints if the trial loses (a whole rebuild per trial was two thirds of
            // 10 robots x 2 checkpoints).
            const std::vector<Eigen::Vector2d> saved = ScopeWaypoints(pt->tree, pt->policy, scope);
            SetLastOrders(scenario, id, list, pt);
            const double v =
                rest + Alternate(scenario, trial_options, nullptr, pt->tree, &pt->policy, stats,
                                 rounds, &converged, ScopeOf(pt->tree, id));
            if (v > value + 1e-12 * std::max(1.0, std::abs(value))) {
              value = v;
              kept = improved = changed = true;
              list = OrdersAt(pt->tree, id);  // as applied
              continue;
            }
            list = before;
            pt->tree.SetLastFinishOrders(id, here);
            SetScopeWaypoints(pt->tree, saved, scope, &pt->policy);
            continue;
          }
          // Deeper, a trial changes the subtree's shape: it is built as a tree of its own, and
          // the whole tree only for a kept trial (a whole rebuild per trial was half of 6
          // robots x 4 checkpoints).
          if (!below) below = ScenarioBelow(scenario, *pt, id);
          PolicyTree trial = RebuildBelow(*below, options, *pt, current, id);
          const double v =
              rest + Alternate(*below, trial_options, nullptr, trial.tree, &trial.policy, stats,
                               rounds, &converged, ScopeOf(trial.tree, 0));
          if (!(v > value + 1e-12 * std::max(1.0, std::abs(value)))) {
            list = before;
            continue;
          }
          PolicyTree candidate = Rebuild(scenario, options, *pt, current);
          const int at = NodeOfKey(candidate.tree, key);
          if (at < 0) throw std::logic_error("SearchFinishOrders: a kept trial's node is gone");
          // The trial's subtree is the candidate's, node for node (RebuildBelow).
          const Scope mine = ScopeOf(candidate.tree, at);
          for (std::size_t w = 0; w < mine.decision_nodes.size(); ++w) {
            const BeliefNode& to = candidate.tree.node(mine.decision_nodes[w]);
            for (int r = 0; r < scenario.num_robots(); ++r) {
              if (!Contains(to.alive, r)) continue;
              candidate.policy.waypoint(to.decision_index, r) =
                  trial.policy.waypoint(static_cast<int>(w), r);
            }
          }
          value = v;
          *pt = std::move(candidate);
          current = OrdersOf(pt->tree);
          kept = improved = changed = true;
        }
      }
      if (kept) --p;  // the same knowledge state again, in the rebuilt tree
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

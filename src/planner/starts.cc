#include "planner/starts.h"

#include <algorithm>
#include <cstddef>

#include "model/evaluate_internal.h"
#include "model/leaf_rules.h"

namespace hedge::internal {

std::vector<std::vector<int>> CandidateAssignments(const Scenario& scenario, RobotSet robots,
                                                   const std::vector<Eigen::Vector2d>& positions,
                                                   DestinationSet open, int max_count) {
  const int n = scenario.num_robots();
  std::vector<int> members, columns;
  for (int i = 0; i < n; ++i)
    if (Contains(robots, i)) members.push_back(i);
  for (int d = 0; d < scenario.num_destinations(); ++d)
    if (Contains(open, d)) columns.push_back(d);
  // Ranked by the total psi of driving straight there (docs/model.md), as from tau_0: the time
  // the robots are at `positions` shifts every total by the same amount. The psi of each pair
  // is computed once (it was recomputed inside the sort's comparator: 12 robots x 4,096 root
  // outcomes spent minutes there).
  std::vector<double> psi(static_cast<std::size_t>(n) * columns.size(), 0.0);
  for (int i : members) {
    for (std::size_t c = 0; c < columns.size(); ++c) {
      psi[i * columns.size() + c] = DriveTo(scenario, i, 0, positions[i], columns[c]).reward;
    }
  }
  std::vector<std::vector<int>> maps;
  std::vector<double> values;
  // Depth-first over injective maps with exactly min(#robots, #open) assigned robots.
  const int r = static_cast<int>(members.size());
  const int assigned = std::min<int>(r, static_cast<int>(columns.size()));
  std::vector<int> target(n, -1), column_of(n, -1);
  std::vector<bool> used(columns.size(), false);
  auto recurse = [&](auto&& self, int k, int count) -> void {
    if (maps.size() >= kMaxEnumeratedAssignments) return;
    if (k == r) {
      if (count != assigned) return;
      maps.push_back(target);
      double total = 0.0;  // in member order, as before
      for (int i : members) {
        if (target[i] >= 0) total += psi[i * columns.size() + column_of[i]];
      }
      values.push_back(total);
      return;
    }
    if (r - k > assigned - count) self(self, k + 1, count);  // this robot may go unassigned
    for (std::size_t c = 0; c < columns.size(); ++c) {
      if (used[c]) continue;
      used[c] = true;
      target[members[k]] = columns[c];
      column_of[members[k]] = static_cast<int>(c);
      self(self, k + 1, count + 1);
      target[members[k]] = -1;
      column_of[members[k]] = -1;
      used[c] = false;
    }
  };
  recurse(recurse, 0, 0);
  std::vector<int> order(maps.size());
  for (std::size_t m = 0; m < order.size(); ++m) order[m] = static_cast<int>(m);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return values[a] > values[b]; });
  if (static_cast<int>(order.size()) > max_count) order.resize(std::max(0, max_count));
  std::vector<std::vector<int>> best;
  best.reserve(order.size());
  for (int m : order) best.push_back(std::move(maps[m]));
  return best;
}

std::int64_t CountCandidateAssignments(int robots, int open, int max_count) {
  // C(robots, a) * open! / (open - a)! maps with a = min(robots, open) assigned, capped.
  const int a = std::min(robots, open);
  const std::int64_t cap = std::min<std::int64_t>(max_count, kMaxEnumeratedAssignments);
  double count = 1.0;
  for (int t = 0; t < a; ++t) count *= static_cast<double>(robots - t) / (t + 1) * (open - t);
  return std::min<std::int64_t>(cap, static_cast<std::int64_t>(std::min(count + 0.5, 1e18)));
}

bool CanFinishEarly(const Scenario& scenario) {
  const double last = scenario.CheckpointTime(scenario.num_checkpoints());
  for (const Robot& robot : scenario.robots) {
    for (const Destination& destination : scenario.destinations) {
      if ((destination.position - robot.start).norm() / robot.speed <= last) return true;
    }
  }
  return false;
}

std::vector<int> ChoicesOf(const Scenario& scenario, const BeliefTree& tree, const Policy& policy) {
  Choices chosen;
  EvaluateRequest request;
  request.chosen = &chosen;
  EvaluatePolicy(scenario, tree, policy, request);
  return chosen.destination;
}

}  // namespace hedge::internal

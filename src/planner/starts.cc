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
  for (int i = 0; i < n; ++i) if (Contains(robots, i)) members.push_back(i);
  for (int d = 0; d < scenario.num_destinations(); ++d) if (Contains(open, d)) columns.push_back(d);
  // Ranked by the total psi of driving straight there (docs/model.md), as from tau_0: the time
  // the robots are at `positions` shifts every total by the same amount.
  auto value_of = [&](const std::vector<int>& target) {
    double total = 0.0;
    for (int i : members) {
      if (target[i] >= 0) total += DriveTo(scenario, i, 0, positions[i], target[i]).reward;
    }
    return total;
  };
  std::vector<std::vector<int>> maps;
  // Depth-first over injective maps with exactly min(#robots, #open) assigned robots.
  const int r = static_cast<int>(members.size());
  const int assigned = std::min<int>(r, static_cast<int>(columns.size()));
  std::vector<int> target(n, -1);
  std::vector<bool> used(columns.size(), false);
  constexpr std::size_t kMaxEnumerated = 5040;
  auto recurse = [&](auto&& self, int k, int count) -> void {
    if (maps.size() >= kMaxEnumerated) return;
    if (k == r) {
      if (count == assigned) maps.push_back(target);
      return;
    }
    if (r - k > assigned - count) self(self, k + 1, count);  // this robot may go unassigned
    for (std::size_t c = 0; c < columns.size(); ++c) {
      if (used[c]) continue;
      used[c] = true;
      target[members[k]] = columns[c];
      self(self, k + 1, count + 1);
      target[members[k]] = -1;
      used[c] = false;
    }
  };
  recurse(recurse, 0, 0);
  std::stable_sort(maps.begin(), maps.end(), [&](const auto& a, const auto& b) {
    return value_of(a) > value_of(b);
  });
  if (static_cast<int>(maps.size()) > max_count) maps.resize(max_count);
  return maps;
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

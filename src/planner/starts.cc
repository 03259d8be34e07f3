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
  // The best max_count so far, best first (ties: the earlier map first, as a stable sort of
  // every map would put them), so that only those are kept: 10 robots x 2 checkpoints asked for
  // the best few of 5,040 maps at each of 1,024 first-level subtrees, and building and sorting
  // every map was an eighth of its time.
  struct Ranked {
    double value;
    std::vector<int> map;
  };
  std::vector<Ranked> best;
  const std::size_t keep = static_cast<std::size_t>(std::max(0, max_count));
  std::size_t enumerated = 0;
  // Depth-first over injective maps with exactly min(#robots, #open) assigned robots.
  const int r = static_cast<int>(members.size());
  const int assigned = std::min<int>(r, static_cast<int>(columns.size()));
  std::vector<int> target(n, -1);
  std::vector<bool> used(columns.size(), false);
  // `total` is the map's psi so far, added in member order as the depth-first search goes (one
  // addition per step, not a sum over the members at every leaf).
  auto recurse = [&](auto&& self, int k, int count, double total) -> void {
    if (enumerated >= kMaxEnumeratedAssignments) return;
    if (k == r) {
      if (count != assigned) return;
      ++enumerated;
      if (best.size() == keep && (keep == 0 || !(total > best.back().value))) return;
      // After every kept map of at least this value: the earlier of equal ones stays first.
      const auto at = std::upper_bound(best.begin(), best.end(), total,
                                       [](double v, const Ranked& b) { return v > b.value; });
      best.insert(at, Ranked{total, target});
      if (best.size() > keep) best.pop_back();
      return;
    }
    // This robot may go unassigned.
    if (r - k > assigned - count) self(self, k + 1, count, total);
    const int i = members[k];
    for (std::size_t c = 0; c < columns.size(); ++c) {
      if (used[c]) continue;
      used[c] = true;
      target[i] = columns[c];
      self(self, k + 1, count + 1, total + psi[i * columns.size() + c]);
      target[i] = -1;
      used[c] = false;
    }
  };
  recurse(recurse, 0, 0, 0.0);
  std::vector<std::vector<int>> maps;
  maps.reserve(best.size());
  for (Ranked& ranked : best) maps.push_back(std::move(ranked.map));
  return maps;
}

std::int64_t CountCandidateAssignments(int robots, int open, int max_count) {
  // C(robots, a) * open! / (open - a)! maps with a = min(robots, open) assigned, capped.
  const int a = std::min(robots, open);
  const std::int64_t cap = std::min<std::int64_t>(max_count, kMaxEnumeratedAssignments);
  double count = 1.0;
  for (int t = 0; t < a; ++t) count *= static_cast<double>(robots - t) / (t + 1) * (open - t);
  return std::min<std::int64_t>(cap, static_cast<std::int64_t>(std::min(count + 0.5, 1e18)));
}

namespace {

// Whether some robot could reach some destination by (or, `strictly`, before) the last
// checkpoint.
bool CanReachBy(const Scenario& scenario, bool strictly) {
  const double last = scenario.CheckpointTime(scenario.num_checkpoints());
  for (const Robot& robot : scenario.robots) {
    for (const Destination& destination : scenario.destinations) {
      const double arrival = (destination.position - robot.start).norm() / robot.speed;
      if (strictly ? arrival < last : arrival <= last) return true;
    }
  }
  return false;
}

}  // namespace

bool CanFinishEarly(const Scenario& scenario) { return CanReachBy(scenario, false); }

bool CanFinishBeforeLast(const Scenario& scenario) { return CanReachBy(scenario, true); }

std::vector<int> ChoicesOf(const Scenario& scenario, const BeliefTree& tree, const Policy& policy) {
  Choices chosen;
  EvaluateRequest request;
  request.chosen = &chosen;
  EvaluatePolicy(scenario, tree, policy, request);
  return chosen.destination;
}

}  // namespace hedge::internal

#include "planner/searches.h"

#include <algorithm>
#include <cstddef>
#include <vector>

#include <Eigen/Core>

#include "hedge/baselines.h"
#include "planner/solve.h"

namespace hedge::internal {
namespace {

// A two-robot start that follows a coarser plan's both-alive paths, each robot moving along
// its coarse polyline at constant speed between the coarse checkpoints (so within reach).
PolicyTree FollowChain(const Scenario& scenario, const Planner::Options& options,
                       const Scenario& coarse_scenario, const PolicyTree& coarse) {
  // The coarse both-alive chain: the decision node reached with nobody dead at each checkpoint.
  std::vector<double> times = {0.0};
  std::vector<std::vector<Eigen::Vector2d>> path(scenario.num_robots());
  for (int i = 0; i < scenario.num_robots(); ++i) path[i].push_back(scenario.robots[i].start);
  for (int id : coarse.tree.decision_nodes()) {
    const BeliefNode& node = coarse.tree.node(id);
    if (node.dead != 0 || node.finished != 0) continue;
    times.push_back(coarse_scenario.CheckpointTime(node.checkpoint + 1));
    for (int i = 0; i < scenario.num_robots(); ++i) {
      path[i].push_back(coarse.policy.waypoint(node.decision_index, i));
    }
  }
  // The first coarse time at or after t, by bisection (a scan made k = 1,024 quadratic).
  auto at = [&](int i, double t) -> Eigen::Vector2d {
    const auto after = std::lower_bound(times.begin() + 1, times.end(), t);
    if (after == times.end()) return path[i].back();
    const std::size_t j = static_cast<std::size_t>(after - times.begin());
    const double f = (t - times[j - 1]) / (times[j] - times[j - 1]);
    return path[i][j - 1] + f * (path[i][j] - path[i][j - 1]);
  };
  return BuildPolicy(scenario, options.tree,
                     [&](const BeliefTree& tree, const BeliefNode& node,
                         const std::vector<Eigen::Vector2d>& positions, std::vector<Move>& moves) {
                       const double t = scenario.CheckpointTime(node.checkpoint + 1);
                       for (int i = 0; i < tree.num_robots(); ++i) {
                         if (!Contains(node.alive, i)) continue;
                         // Clamped, since rounding may put the target a hair out of reach.
                         const Eigen::Vector2d step = at(i, t) - positions[i];
                         const double radius = ReachRadius(scenario, tree, node.id, i);
                         moves[i].waypoint =
                             step.norm() <= radius
                                 ? at(i, t)
                                 : Eigen::Vector2d(positions[i] + step * (radius / step.norm()));
                       }
                     });
}

}  // namespace

std::vector<PolicyTree> CoarseToFineStarts(const Planner::Options& options,
                                           const Scenario& scenario, const StopCondition& stop) {
  const int k = scenario.num_checkpoints();
  Scenario coarse = scenario;
  coarse.checkpoints.clear();
  for (int j = k % 2 == 0 ? 2 : 1; j <= k; j += 2)
    coarse.checkpoints.push_back(scenario.CheckpointTime(j));
  std::vector<PolicyTree> coarse_chains;
  SolvePlan(options, coarse, Clock::now(), stop, &coarse_chains, nullptr);
  std::vector<PolicyTree> starts;
  for (const PolicyTree& chain : coarse_chains)
    starts.push_back(FollowChain(scenario, options, coarse, chain));
  return starts;
}

}  // namespace hedge::internal

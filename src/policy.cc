#include "hedge/policy.h"

#include <stdexcept>

#include <fmt/format.h>

namespace hedge {

Eigen::Vector2d PositionAt(const Scenario& scenario, const BeliefTree& tree, const Policy& policy,
                           int node, int robot) {
  const int parent = tree.node(node).parent;
  if (parent < 0) return scenario.robots[robot].start;
  return policy.waypoint(tree.node(parent).decision_index, robot);
}

double ReachRadius(const Scenario& scenario, const BeliefTree& tree, int node, int robot) {
  const int j = tree.node(node).checkpoint;
  return scenario.robots[robot].speed * (scenario.CheckpointTime(j + 1) - scenario.CheckpointTime(j));
}

std::vector<std::string> CheckReachable(const Scenario& scenario, const BeliefTree& tree,
                                        const Policy& policy, double tolerance) {
  std::vector<std::string> problems;
  for (int id : tree.decision_nodes()) {
    const BeliefNode& node = tree.node(id);
    for (int i = 0; i < scenario.num_robots(); ++i) {
      if (!Contains(node.alive, i)) continue;
      const double step =
          (policy.waypoint(node.decision_index, i) - PositionAt(scenario, tree, policy, id, i)).norm();
      const double radius = ReachRadius(scenario, tree, id, i);
      if (!(step <= radius + tolerance)) {
        problems.push_back(fmt::format("node {}: robot {} moves {} but can reach only {}", id,
                                       scenario.robots[i].name, step, radius));
      }
    }
  }
  return problems;
}

Policy StraightPolicy(const Scenario& scenario, const BeliefTree& tree,
                      const std::vector<int>& target) {
  const int n = scenario.num_robots();
  if (static_cast<int>(target.size()) != n) {
    throw std::invalid_argument(
        fmt::format("StraightPolicy: {} targets given for {} robots", target.size(), n));
  }
  Policy policy;
  policy.num_robots = n;
  policy.waypoints.assign(static_cast<std::size_t>(tree.num_decision_nodes()) * n,
                          Eigen::Vector2d::Zero());
  for (int id : tree.decision_nodes()) {  // parents first, so positions are already set
    const BeliefNode& node = tree.node(id);
    for (int i = 0; i < n; ++i) {
      if (!Contains(node.alive, i)) continue;
      const Eigen::Vector2d from = PositionAt(scenario, tree, policy, id, i);
      const Eigen::Vector2d to = scenario.destinations.at(target[i]).position;
      const double radius = ReachRadius(scenario, tree, id, i);
      const double distance = (to - from).norm();
      policy.waypoint(node.decision_index, i) =
          distance <= radius ? to : Eigen::Vector2d(from + (to - from) * (radius / distance));
    }
  }
  return policy;
}

}  // namespace hedge

// Policy: a waypoint for every robot alive at every decision node of a belief tree.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "hedge/belief_tree.h"
#include "hedge/scenario.h"

namespace hedge {

struct Policy {
  int num_robots = 0;
  // waypoints[decision_index * num_robots + robot]: where the robot is at the next checkpoint
  // in that knowledge state. Entries of robots not alive at the node are unused.
  std::vector<Eigen::Vector2d> waypoints;

  Eigen::Vector2d& waypoint(int decision_index, int robot) {
    return waypoints[static_cast<std::size_t>(decision_index) * num_robots + robot];
  }
  const Eigen::Vector2d& waypoint(int decision_index, int robot) const {
    return waypoints[static_cast<std::size_t>(decision_index) * num_robots + robot];
  }
};

// Where `robot` is at the checkpoint of `node`: its start at the root, else the waypoint its
// parent decision node gave it.
Eigen::Vector2d PositionAt(const Scenario& scenario, const BeliefTree& tree, const Policy& policy,
                           int node, int robot);

// Radius of the disc `robot` can reach between the checkpoint of decision node `node` and the
// next one.
double ReachRadius(const Scenario& scenario, const BeliefTree& tree, int node, int robot);

// Every waypoint outside its reach disc (beyond `tolerance`), one message each. Empty if the
// policy can be driven.
std::vector<std::string> CheckReachable(const Scenario& scenario, const BeliefTree& tree,
                                        const Policy& policy, double tolerance = 1e-9);

// Each alive robot at every decision node heads straight for `target[robot]` at full speed
// (stopping on arrival); the thesis' never-switch paths.
Policy StraightPolicy(const Scenario& scenario, const BeliefTree& tree,
                      const std::vector<int>& target);

}  // namespace hedge

// Leaf rules of MODEL.md written for the simulator (and reused by the baselines), on purpose
// independently of the evaluator's: the simulator is its check.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "hedge/belief_tree.h"
#include "hedge/scenario.h"

namespace hedge::internal {

// One robot driving straight from `from` (where it is at tau_j) to destination d.
struct Drive {
  double arrival = 0.0;
  // psi = M_d - c * arrival.
  double reward = 0.0;
  // The checkpoint at which the finish is reported: the first tau_r >= arrival (r >= 1), or
  // tau_k when the robot arrives after it (nobody fails after tau_k); 0 when k = 0.
  int report = 0;
};
Drive DriveTo(const Scenario& scenario, int robot, int j, const Eigen::Vector2d& from, int d);

// MODEL.md "Lone survivor": the open destination maximising P(alive at report | alive at tau_j)
// * psi, the first on ties; -1 when nothing is open.
int BestLoneDestination(const Scenario& scenario, int robot, int j, const Eigen::Vector2d& from,
                        DestinationSet open);

// As if nobody will fail: the open destination with the largest psi, the first on ties; -1
// when nothing is open.
int BestUncertainFreeDestination(const Scenario& scenario, int robot, int j,
                                 const Eigen::Vector2d& from, DestinationSet open);

// MODEL.md "Final assignment": robots[r] at positions[r] (at tau_j) take distinct open
// destinations maximising the total psi. Returns the destination of each listed robot, -1 for
// a robot left without one.
std::vector<int> BestAssignment(const Scenario& scenario, int j, const std::vector<int>& robots,
                                const std::vector<Eigen::Vector2d>& positions,
                                DestinationSet open);

}  // namespace hedge::internal

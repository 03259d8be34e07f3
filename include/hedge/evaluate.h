// Exact expected reward of a policy by backward induction over the belief tree (docs/model.md
// "Reward"), its gradient, and the per-outcome breakdown.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "hedge/belief_tree.h"
#include "hedge/policy.h"
#include "hedge/scenario.h"

namespace hedge {

// The route one robot drives once its route is fixed.
struct Route {
  int robot = -1;
  int destination = -1;
  double arrival = 0.0;
  // Chance, from time 0, that the robot reaches this outcome and is alive when it reports.
  double completion_probability = 0.0;
  // psi = M_d - c * arrival.
  double reward = 0.0;
};

// A leaf of the tree with at least one survivor: the remaining routes are fixed. (Also used for
// the finishes ordered at a decision node.)
struct Outcome {
  int node = -1;
  double probability = 0.0;
  std::vector<Route> routes;
  // This outcome's share of the expected reward: sum of completion_probability * reward.
  double contribution = 0.0;
};

struct Evaluation {
  double expected_reward = 0.0;
  std::vector<Outcome> outcomes;  // in the order of tree.outcome_nodes()
  // Finishes ordered before the last checkpoint: one entry per decision node that sends robots
  // to finish (node = that decision node), its routes the finishers'.
  std::vector<Outcome> finishes;
};

Evaluation Evaluate(const Scenario& scenario, const BeliefTree& tree, const Policy& policy);

struct ValueAndGradient {
  double value = 0.0;
  // d value / d waypoint, laid out as Policy::waypoints (zero for unused entries). Taken with
  // every discrete choice (who goes where) held at its optimum for the given waypoints.
  std::vector<Eigen::Vector2d> gradient;
};
ValueAndGradient ExpectedRewardAndGradient(const Scenario& scenario, const BeliefTree& tree,
                                           const Policy& policy);

}  // namespace hedge

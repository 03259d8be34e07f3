// The evaluator's core, shared by Evaluate and the planner: the expected reward with the
// discrete choices (who goes where at each outcome) either derived or held fixed.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "hedge/belief_tree.h"
#include "hedge/evaluate.h"
#include "hedge/policy.h"
#include "hedge/scenario.h"

namespace hedge::internal {

// destination[outcome * num_robots + robot]: where the robot drives in that outcome (the
// index into tree.outcome_nodes()), or -1 if it drives nowhere.
struct Choices {
  std::vector<int> destination;
};

// Chance that `robot`, alive at tau_from, is alive at the checkpoint where it reports a finish
// at time `arrival`: the first checkpoint at or after it, or tau_k after the last.
double ReportProbability(const Scenario& scenario, int robot, int from, double arrival);

struct EvaluateRequest {
  // When set, these choices are used instead of the best ones: the objective is then concave
  // in the waypoints (a positively weighted sum of -|d - x| terms).
  const Choices* fixed = nullptr;
  // When set, only these decision nodes' finishes and these outcomes (indices into
  // tree.outcome_nodes()) are counted: a subtree's share of the expected reward, at a cost in
  // proportion to its size.
  const std::vector<int>* only_decision_nodes = nullptr;
  const std::vector<int>* only_outcomes = nullptr;
  // Outputs, each filled when non-null.
  Choices* chosen = nullptr;
  std::vector<Eigen::Vector2d>* gradient = nullptr;
  std::vector<Outcome>* outcomes = nullptr;
  std::vector<Outcome>* finishes = nullptr;
};

double EvaluatePolicy(const Scenario& scenario, const BeliefTree& tree, const Policy& policy,
                      const EvaluateRequest& request);

}  // namespace hedge::internal

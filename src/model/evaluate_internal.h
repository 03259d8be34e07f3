// The evaluator's core, shared by Evaluate and the planner: the expected reward with the
// discrete choices (who goes where at each outcome) derived by the leaf rules, over the whole
// tree or a part of it.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "hedge/belief_tree.h"
#include "hedge/evaluate.h"
#include "hedge/policy.h"
#include "hedge/scenario.h"
#include "model/leaf_rules.h"  // ReportProbability, for the planner's surrogate

namespace hedge::internal {

// destination[outcome * num_robots + robot]: where the robot drives in that outcome (the
// index into tree.outcome_nodes()), or -1 if it drives nowhere.
struct Choices {
  std::vector<int> destination;
};

struct EvaluateRequest {
  // When set, only these decision nodes' finishes and these outcomes (indices into
  // tree.outcome_nodes()) are counted: a subtree's share of the expected reward, at a cost in
  // proportion to its size.
  const std::vector<int>* only_decision_nodes = nullptr;
  const std::vector<int>* only_outcomes = nullptr;
  // Outputs, each filled when non-null. With only_outcomes, `chosen` is sized for the whole
  // tree and rewritten at those outcomes only: its other entries are left as they were, and
  // mean nothing to this tree.
  Choices* chosen = nullptr;
  std::vector<Eigen::Vector2d>* gradient = nullptr;
  std::vector<Outcome>* outcomes = nullptr;
  std::vector<Outcome>* finishes = nullptr;
};

double EvaluatePolicy(const Scenario& scenario, const BeliefTree& tree, const Policy& policy,
                      const EvaluateRequest& request);

}  // namespace hedge::internal

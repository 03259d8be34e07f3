#include "hedge/evaluate.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

#include "evaluate_internal.h"
#include "hedge/assignment.h"

namespace hedge {
namespace internal {

double ReportProbability(const Scenario& scenario, int robot, int from, double arrival) {
  // First checkpoint at or after the arrival (checkpoints are sorted), never before `from`.
  const auto& tau = scenario.checkpoints;
  const int first = static_cast<int>(std::lower_bound(tau.begin(), tau.end(), arrival) - tau.begin()) + 1;
  const int report = std::clamp(first, from, scenario.num_checkpoints());
  return scenario.SurvivalProbability(robot, from, report);
}

namespace {

// The term of one robot driving from `x` to destination `d` at an outcome at tau_j.
struct Leg {
  double arrival;
  double reward;      // psi
  double report;      // chance of being alive to report, given alive at tau_j
  Eigen::Vector2d d_reward_d_x;  // d psi / d x
};

Leg MakeLeg(const Scenario& scenario, int robot, int j, const Eigen::Vector2d& x, int d) {
  const Robot& r = scenario.robots[robot];
  const Destination& dest = scenario.destinations[d];
  const Eigen::Vector2d delta = x - dest.position;
  const double distance = delta.norm();
  Leg leg;
  leg.arrival = scenario.CheckpointTime(j) + distance / r.speed;
  leg.reward = dest.reward - scenario.time_cost * leg.arrival;
  leg.report = ReportProbability(scenario, robot, j, leg.arrival);
  // At the destination itself the distance has no gradient; zero is a valid supergradient.
  leg.d_reward_d_x = distance > 0.0 ? Eigen::Vector2d(-scenario.time_cost / r.speed * delta / distance)
                                    : Eigen::Vector2d::Zero();
  return leg;
}

}  // namespace

double EvaluatePolicy(const Scenario& scenario, const BeliefTree& tree, const Policy& policy,
                      const EvaluateRequest& request) {
  const int n = scenario.num_robots();
  const int m = scenario.num_destinations();
  const auto& outcome_nodes = tree.outcome_nodes();
  if (request.chosen) request.chosen->destination.assign(outcome_nodes.size() * n, -1);
  if (request.gradient) request.gradient->assign(policy.waypoints.size(), Eigen::Vector2d::Zero());
  if (request.outcomes) request.outcomes->clear();
  if (request.finishes) request.finishes->clear();

  // Adds one robot's counted reward for driving from its position at `node` to `d`.
  auto add_leg = [&](const BeliefNode& node, int i, int d, double report, const Leg& leg,
                     Outcome* outcome) {
    const double weight = node.probability * report;
    outcome->contribution += weight * leg.reward;
    if (request.gradient && node.parent >= 0) {
      const int w = tree.node(node.parent).decision_index;
      (*request.gradient)[static_cast<std::size_t>(w) * n + i] += weight * leg.d_reward_d_x;
    }
    if (request.outcomes || request.finishes) {
      outcome->routes.push_back({i, d, leg.arrival, weight, leg.reward});
    }
  };

  double total = 0.0;
  // Finishes before the last checkpoint: counted iff the finisher survives to report at the
  // next checkpoint.
  for (int id : request.only_decision_nodes ? *request.only_decision_nodes : tree.decision_nodes()) {
    const BeliefNode& node = tree.node(id);
    if (node.finishing == 0) continue;
    Outcome finish;
    finish.node = id;
    finish.probability = node.probability;
    for (int i = 0; i < n; ++i) {
      if (!Contains(node.finishing, i)) continue;
      const int d = tree.FinishDestination(id, i);
      const Eigen::Vector2d x = PositionAt(scenario, tree, policy, id, i);
      const Leg leg = MakeLeg(scenario, i, node.checkpoint, x, d);
      const double report = scenario.SurvivalProbability(i, node.checkpoint, node.checkpoint + 1);
      add_leg(node, i, d, report, leg, &finish);
    }
    total += finish.contribution;
    if (request.finishes) request.finishes->push_back(std::move(finish));
  }

  std::vector<int> robots;
  std::vector<Eigen::Vector2d> positions;
  std::vector<int> open;
  std::vector<int> destination_of(n, -1);
  Eigen::MatrixXd rewards;
  const std::size_t num_outcomes =
      request.only_outcomes ? request.only_outcomes->size() : outcome_nodes.size();
  for (std::size_t index = 0; index < num_outcomes; ++index) {
    const std::size_t o = request.only_outcomes ? (*request.only_outcomes)[index] : index;
    const BeliefNode& node = tree.node(outcome_nodes[o]);
    robots.clear();
    positions.clear();
    for (int i = 0; i < n; ++i) {
      if (!Contains(node.alive, i)) continue;
      robots.push_back(i);
      positions.push_back(PositionAt(scenario, tree, policy, node.id, i));
    }
    open.clear();
    for (int d = 0; d < m; ++d) {
      if (!Contains(node.closed, d)) open.push_back(d);
    }
    const int a = static_cast<int>(robots.size());
    std::fill(destination_of.begin(), destination_of.end(), -1);
    if (request.fixed) {
      for (int i : robots) destination_of[i] = request.fixed->destination[o * n + i];
    } else if (!policy.routes.empty()) {
      for (int i : robots) destination_of[i] = policy.routes[o * n + i];
    } else if (a == 1) {
      // Lone survivor: the open destination with the largest expected counted reward.
      double best = -INFINITY;
      for (int d : open) {
        const Leg leg = MakeLeg(scenario, robots[0], node.checkpoint, positions[0], d);
        if (leg.report * leg.reward > best) {
          best = leg.report * leg.reward;
          destination_of[robots[0]] = d;
        }
      }
    } else if (!open.empty()) {
      // Last checkpoint: nobody fails any more, so every reward counts in full.
      rewards.resize(a, static_cast<Eigen::Index>(open.size()));
      for (int r = 0; r < a; ++r) {
        for (std::size_t c = 0; c < open.size(); ++c) {
          rewards(r, c) = MakeLeg(scenario, robots[r], node.checkpoint, positions[r], open[c]).reward;
        }
      }
      const Assignment assignment = MaxRewardAssignment(rewards);
      for (int r = 0; r < a; ++r) {
        const int c = assignment.column_of_row[r];
        destination_of[robots[r]] = c < 0 ? -1 : open[c];
      }
    }

    Outcome outcome;
    outcome.node = node.id;
    outcome.probability = node.probability;
    for (int r = 0; r < a; ++r) {
      const int i = robots[r];
      const int d = destination_of[i];
      if (request.chosen) request.chosen->destination[o * n + i] = d;
      if (d < 0) continue;
      const Leg leg = MakeLeg(scenario, i, node.checkpoint, positions[r], d);
      add_leg(node, i, d, leg.report, leg, &outcome);
    }
    total += outcome.contribution;
    if (request.outcomes) request.outcomes->push_back(std::move(outcome));
  }
  return total;
}

}  // namespace internal

namespace {
void RequireFit(const char* caller, const Scenario& scenario, const BeliefTree& tree,
                const Policy& policy) {
  if (std::string why = WhyPolicyDoesNotFit(scenario, tree, policy); !why.empty()) {
    throw std::invalid_argument(fmt::format("{}: {}", caller, why));
  }
}
}  // namespace

Evaluation Evaluate(const Scenario& scenario, const BeliefTree& tree, const Policy& policy) {
  RequireFit("Evaluate", scenario, tree, policy);
  Evaluation evaluation;
  internal::EvaluateRequest request;
  request.outcomes = &evaluation.outcomes;
  request.finishes = &evaluation.finishes;
  evaluation.expected_reward = internal::EvaluatePolicy(scenario, tree, policy, request);
  return evaluation;
}

ValueAndGradient ExpectedRewardAndGradient(const Scenario& scenario, const BeliefTree& tree,
                                           const Policy& policy) {
  RequireFit("ExpectedRewardAndGradient", scenario, tree, policy);
  ValueAndGradient result;
  internal::EvaluateRequest request;
  request.gradient = &result.gradient;
  result.value = internal::EvaluatePolicy(scenario, tree, policy, request);
  return result;
}

}  // namespace hedge

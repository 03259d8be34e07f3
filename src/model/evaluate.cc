#include "hedge/evaluate.h"

#include <algorithm>
#include <stdexcept>

#include <fmt/format.h>

#include "model/evaluate_internal.h"
#include "model/leaf_rules.h"

namespace hedge {
namespace internal {
namespace {

// Resets the final destinations the request will fill: only the outcomes evaluated when the
// request names them (the planner evaluates small subtrees of large trees thousands of times).
void ResetChosen(const EvaluateRequest& request, std::size_t num_outcomes, int n) {
  std::vector<int>& chosen = request.chosen->destination;
  if (request.only_outcomes && chosen.size() == num_outcomes * n) {
    for (const int o : *request.only_outcomes) {
      std::fill_n(chosen.begin() + static_cast<std::ptrdiff_t>(o) * n, n, -1);
    }
  } else {
    chosen.assign(num_outcomes * n, -1);
  }
}

// The final assignment at outcome nodes, with the rewards psi(i, d) from where the robots are
// at one parent node shared by all its outcomes (their positions are its waypoints): each row
// is computed once per parent, as the outcomes come in tree order.
class FinalAssignments {
 public:
  explicit FinalAssignments(const Scenario& scenario)
      : scenario_(scenario),
        m_(scenario.num_destinations()),
        parent_psi_(scenario.num_robots(), m_),
        ready_(scenario.num_robots(), 0) {}

  std::vector<int> Of(const BeliefNode& node, const std::vector<int>& robots,
                      const std::vector<Eigen::Vector2d>& positions, DestinationSet open) {
    if (node.parent != parent_) {
      parent_ = node.parent;
      std::fill(ready_.begin(), ready_.end(), 0);
    }
    columns_.clear();
    for (int d = 0; d < m_; ++d) {
      if (Contains(open, d)) columns_.push_back(d);
    }
    const int a = static_cast<int>(robots.size());
    psi_.resize(a, static_cast<Eigen::Index>(columns_.size()));
    for (int r = 0; r < a; ++r) {
      const int i = robots[r];
      if (!ready_[i]) {
        for (int d = 0; d < m_; ++d) {
          parent_psi_(i, d) = DriveTo(scenario_, i, node.checkpoint, positions[r], d).reward;
        }
        ready_[i] = 1;
      }
      for (std::size_t c = 0; c < columns_.size(); ++c) psi_(r, c) = parent_psi_(i, columns_[c]);
    }
    return AssignmentFromRewards(scenario_, psi_, columns_);
  }

 private:
  const Scenario& scenario_;
  int m_;
  Eigen::MatrixXd parent_psi_;
  std::vector<char> ready_;
  int parent_ = -2;
  std::vector<int> columns_;
  Eigen::MatrixXd psi_;
};

// One evaluation's inputs and the outputs its request asks for, shared by its two sums.
struct Pass {
  const Scenario& scenario;
  const BeliefTree& tree;
  const Policy& policy;
  const EvaluateRequest& request;
  int n;

  // Adds one robot's counted reward for driving from its position at `node` to `d`.
  void AddDrive(const BeliefNode& node, int i, int d, double report, const Drive& drive,
                Outcome* outcome) const {
    const double weight = node.probability * report;
    outcome->contribution += weight * drive.reward;
    if (request.gradient && node.parent >= 0) {
      const int w = tree.node(node.parent).decision_index;
      (*request.gradient)[static_cast<std::size_t>(w) * n + i] += weight * drive.d_reward_d_from;
    }
    if (request.outcomes || request.finishes) {
      outcome->routes.push_back({i, d, drive.arrival, weight, drive.reward});
    }
  }
};

// Finishes before the last checkpoint: counted iff the finisher survives to report at the
// next checkpoint (docs/model.md, "Reward": the order came after the exchange at tau_j).
double FinishesReward(const Pass& pass) {
  const auto& [scenario, tree, policy, request, n] = pass;
  double total = 0.0;
  for (int id :
       request.only_decision_nodes ? *request.only_decision_nodes : tree.decision_nodes()) {
    const BeliefNode& node = tree.node(id);
    if (node.finishing == 0) continue;
    Outcome finish;
    finish.node = id;
    finish.probability = node.probability;
    for (int i = 0; i < n; ++i) {
      if (!Contains(node.finishing, i)) continue;
      const int d = tree.FinishDestination(id, i);
      const Eigen::Vector2d x = PositionAt(scenario, tree, policy, id, i);
      const Drive drive = DriveTo(scenario, i, node.checkpoint, x, d);
      const double report = scenario.SurvivalProbability(i, node.checkpoint, node.checkpoint + 1);
      pass.AddDrive(node, i, d, report, drive, &finish);
    }
    total += finish.contribution;
    if (request.finishes) request.finishes->push_back(std::move(finish));
  }
  return total;
}

// The outcomes' final drives (docs/model.md, "Final assignment" and "Lone survivor"), added
// outcome by outcome to `total` (the finishes' sum) so that the sum runs in one order.
double AddOutcomesReward(const Pass& pass, double total) {
  const auto& [scenario, tree, policy, request, n] = pass;
  const auto& outcome_nodes = tree.outcome_nodes();
  std::vector<int> robots;
  std::vector<Eigen::Vector2d> positions;
  std::vector<int> destination;
  FinalAssignments final_assignments(scenario);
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
    // Who drives where: the policy's routes when it fixes them, else the leaf rules.
    const DestinationSet open = tree.OpenDestinations(node.id);
    const int a = static_cast<int>(robots.size());
    if (!policy.routes.empty()) {
      destination.resize(a);
      for (int r = 0; r < a; ++r) destination[r] = policy.routes[o * n + robots[r]];
    } else if (a == 1) {
      destination.assign(
          1, BestLoneDestination(scenario, robots[0], node.checkpoint, positions[0], open));
    } else {
      destination = final_assignments.Of(node, robots, positions, open);
    }

    Outcome outcome;
    outcome.node = node.id;
    outcome.probability = node.probability;
    for (int r = 0; r < a; ++r) {
      const int i = robots[r];
      const int d = destination[r];
      if (request.chosen) request.chosen->destination[o * n + i] = d;
      if (d < 0) continue;
      const Drive drive = DriveTo(scenario, i, node.checkpoint, positions[r], d);
      pass.AddDrive(node, i, d, drive.report_probability, drive, &outcome);
    }
    total += outcome.contribution;
    if (request.outcomes) request.outcomes->push_back(std::move(outcome));
  }
  return total;
}

}  // namespace

double EvaluatePolicy(const Scenario& scenario, const BeliefTree& tree, const Policy& policy,
                      const EvaluateRequest& request) {
  const int n = scenario.num_robots();
  if (request.chosen) ResetChosen(request, tree.outcome_nodes().size(), n);
  if (request.gradient) request.gradient->assign(policy.waypoints.size(), Eigen::Vector2d::Zero());
  if (request.outcomes) request.outcomes->clear();
  if (request.finishes) request.finishes->clear();
  const Pass pass{scenario, tree, policy, request, n};
  return AddOutcomesReward(pass, FinishesReward(pass));
}

}  // namespace internal

namespace {
void RequireFit(const char* caller, const Scenario& scenario, const BeliefTree& tree,
                const Policy& policy) {
  if (std::string why; !PolicyFits(scenario, tree, policy, &why)) {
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

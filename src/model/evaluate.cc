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
// request names them (the planner evaluates small subtrees of large trees thousands of times,
// and the finish-order search changes the number of outcomes between them: a whole reset per
// evaluation was a sixth of 10 robots x 2 checkpoints).
void ResetChosen(const EvaluateRequest& request, std::size_t num_outcomes, int n) {
  std::vector<int>& chosen = request.chosen->destination;
  if (request.only_outcomes) {
    chosen.resize(num_outcomes * n, -1);
    for (const int o : *request.only_outcomes) {
      std::fill_n(chosen.begin() + static_cast<std::ptrdiff_t>(o) * n, n, -1);
    }
  } else {
    chosen.assign(num_outcomes * n, -1);
  }
}

// The final assignment at outcome nodes, from where the robots are at their parent node
// (its waypoints): the outcomes come in tree order, so one parent's drives and rewards psi(i, d)
// are computed once for all of its outcomes, whose survivors are subsets of the same robots
// (FinalAssignmentRule shares the assignments' work).
class FinalAssignments {
 public:
  FinalAssignments(const Scenario& scenario, const BeliefTree& tree, const Policy& policy)
      : scenario_(scenario),
        tree_(tree),
        policy_(policy),
        m_(scenario.num_destinations()),
        row_of_(scenario.num_robots(), -1) {}

  // The destination of each of `robots` (alive at `node`, ascending), -1 for none.
  const std::vector<int>& Of(const BeliefNode& node, const std::vector<int>& robots,
                             DestinationSet open) {
    if (node.parent != parent_) StartParent(node);
    // Below a finisher the open destinations depend on whether it reported.
    if (!columns_ready_ || open != open_) StartColumns(open);
    RobotSet rows = 0;
    for (const int i : robots) rows |= RobotSet{1} << row_of_[i];
    return rule_.Of(rows);
  }

  // The drive of robot i, alive at the last node Of was asked about, to destination d.
  const Drive& DriveOf(int i, int d) const {
    return drives_[static_cast<std::size_t>(row_of_[i]) * m_ + d];
  }

 private:
  // The robots that may survive the parent's interval (alive there and not sent to finish)
  // are the rows; their drives to every destination are the parent's.
  void StartParent(const BeliefNode& node) {
    parent_ = node.parent;
    columns_ready_ = false;
    const RobotSet candidates =
        node.parent < 0 ? node.alive
                        : tree_.node(node.parent).alive & ~tree_.node(node.parent).finishing;
    std::fill(row_of_.begin(), row_of_.end(), -1);
    rows_ = 0;
    for (int i = 0; i < scenario_.num_robots(); ++i) {
      if (Contains(candidates, i)) row_of_[i] = rows_++;
    }
    drives_.resize(static_cast<std::size_t>(rows_) * m_);
    for (int i = 0; i < scenario_.num_robots(); ++i) {
      if (row_of_[i] < 0) continue;
      const Eigen::Vector2d from = PositionAt(scenario_, tree_, policy_, node.id, i);
      for (int d = 0; d < m_; ++d) {
        drives_[static_cast<std::size_t>(row_of_[i]) * m_ + d] =
            DriveTo(scenario_, i, node.checkpoint, from, d);
      }
    }
  }

  // The open destinations are the columns.
  void StartColumns(DestinationSet open) {
    open_ = open;
    columns_.clear();
    for (int d = 0; d < m_; ++d) {
      if (Contains(open, d)) columns_.push_back(d);
    }
    const auto cols = static_cast<Eigen::Index>(columns_.size());
    psi_.resize(rows_, cols);
    for (int r = 0; r < rows_; ++r) {
      for (Eigen::Index c = 0; c < cols; ++c) {
        psi_(r, c) = drives_[static_cast<std::size_t>(r) * m_ + columns_[c]].reward;
      }
    }
    rule_.Reset(scenario_, psi_, columns_);
    columns_ready_ = true;
  }

  const Scenario& scenario_;
  const BeliefTree& tree_;
  const Policy& policy_;
  int m_;
  int parent_ = -2;
  int rows_ = 0;
  bool columns_ready_ = false;
  DestinationSet open_ = 0;
  std::vector<int> row_of_;
  std::vector<Drive> drives_;  // [row * m + destination]
  std::vector<int> columns_;
  Eigen::MatrixXd psi_;
  FinalAssignmentRule rule_;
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
  std::vector<int> destination;
  FinalAssignments final_assignments(scenario, tree, policy);
  const std::size_t num_outcomes =
      request.only_outcomes ? request.only_outcomes->size() : outcome_nodes.size();
  for (std::size_t index = 0; index < num_outcomes; ++index) {
    const std::size_t o = request.only_outcomes ? (*request.only_outcomes)[index] : index;
    const BeliefNode& node = tree.node(outcome_nodes[o]);
    robots.clear();
    for (int i = 0; i < n; ++i) {
      if (Contains(node.alive, i)) robots.push_back(i);
    }
    // Where a robot is (FinalAssignments knows it for the assigned ones).
    // (Through `pass`: clang before 16 cannot capture structured bindings.)
    const auto at = [&pass, &node](int i) {
      return PositionAt(pass.scenario, pass.tree, pass.policy, node.id, i);
    };
    // Who drives where: the policy's routes when it fixes them, else the leaf rules.
    const DestinationSet open = tree.OpenDestinations(node.id);
    const int a = static_cast<int>(robots.size());
    const bool assigned = policy.routes.empty() && a > 1;
    if (!policy.routes.empty()) {
      destination.resize(a);
      for (int r = 0; r < a; ++r) destination[r] = policy.routes[o * n + robots[r]];
    } else if (a == 1) {
      destination.assign(
          1, BestLoneDestination(scenario, robots[0], node.checkpoint, at(robots[0]), open));
    } else {
      destination = final_assignments.Of(node, robots, open);
    }

    Outcome outcome;
    outcome.node = node.id;
    outcome.probability = node.probability;
    for (int r = 0; r < a; ++r) {
      const int i = robots[r];
      const int d = destination[r];
      if (request.chosen) request.chosen->destination[o * n + i] = d;
      if (d < 0) continue;
      const Drive drive = assigned ? final_assignments.DriveOf(i, d)
                                   : DriveTo(scenario, i, node.checkpoint, at(i), d);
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

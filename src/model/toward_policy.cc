// toward:R=D (docs/model.md, "Comparison strategies"): R's waypoints are fixed (the point of
// its reach disc nearest D), the other robots' waypoints are optimised on the exact evaluator
// with Ceres' L-BFGS from several starts, and the best result is kept.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <vector>

#include <ceres/ceres.h>
#include <fmt/format.h>

#include "hedge/baselines.h"
#include "enum_names.h"
#include "model/evaluate_internal.h"
#include "model/disc_map.h"  // the toward robots' others are optimised like the planner's

namespace hedge {
namespace {

// The point of the disc (center, radius) nearest `target`: full speed toward it, stopping on it.
Eigen::Vector2d NearestInDisc(const Eigen::Vector2d& center, double radius,
                              const Eigen::Vector2d& target) {
  const Eigen::Vector2d gap = target - center;
  const double distance = gap.norm();
  return distance <= radius ? target : Eigen::Vector2d(center + gap * (radius / distance));
}

// A disc parameter (model/disc_map.h, shared with the planner) for `offset`, kept off the rim,
// where the radial derivative vanishes and a start could not move inward.
Eigen::Vector2d StartParameter(const Eigen::Vector2d& offset) {
  const double s = offset.norm();
  return internal::DiscParameter(s > 0.98 ? Eigen::Vector2d(offset * (0.98 / s)) : offset);
}

// The others' waypoints as one parameter vector, two per (decision node, robot other than R).
class TowardObjective : public ceres::FirstOrderFunction {
 public:
  TowardObjective(const Scenario& scenario, const BeliefTree& tree, int robot, int destination,
                  const StopCondition& stop)
      : scenario_(scenario),
        tree_(tree),
        robot_(robot),
        stop_(stop),
        target_(scenario.destinations[destination].position) {
    const int n = scenario.num_robots();
    policy_.num_robots = n;
    policy_.waypoints.assign(static_cast<std::size_t>(tree.num_decision_nodes()) * n,
                             Eigen::Vector2d::Zero());
    slot_.assign(policy_.waypoints.size(), -1);
    for (int id : tree.decision_nodes()) {
      const BeliefNode& node = tree.node(id);
      for (int i = 0; i < n; ++i) {
        if (i == robot || !Contains(node.alive, i)) continue;
        slot_[static_cast<std::size_t>(node.decision_index) * n + i] = num_slots_++;
      }
    }
  }

  int NumParameters() const override { return 2 * num_slots_; }

  // Sets every waypoint from u, parents first (a waypoint's disc is centred on the parent's).
  const Policy& Apply(const double* u) const {
    ForEachWaypoint([&](std::size_t w, const Eigen::Vector2d& from, double radius) {
      policy_.waypoints[w] =
          slot_[w] < 0 ? NearestInDisc(from, radius, target_)
                       : Eigen::Vector2d(from + radius * internal::DiscPoint(Slot(u, slot_[w])));
    });
    return policy_;
  }

  // u for desired waypoints `want` (laid out as Policy::waypoints; R's entries ignored): each
  // offset is taken from where the robot is once the earlier waypoints are set.
  std::vector<double> ParametersFor(const std::vector<Eigen::Vector2d>& want) const {
    std::vector<double> u(NumParameters(), 0.0);
    ForEachWaypoint([&](std::size_t w, const Eigen::Vector2d& from, double radius) {
      if (slot_[w] < 0) {
        policy_.waypoints[w] = NearestInDisc(from, radius, target_);
        return;
      }
      const Eigen::Vector2d p =
          radius > 0.0 ? StartParameter((want[w] - from) / radius) : Eigen::Vector2d::Zero();
      u[2 * slot_[w]] = p.x();
      u[2 * slot_[w] + 1] = p.y();
      policy_.waypoints[w] = from + radius * internal::DiscPoint(p);
    });
    return u;
  }

  // Straight-line waypoints: robot i heads for destination heading[i] (R for D) at full speed.
  std::vector<Eigen::Vector2d> Straight(const std::vector<int>& heading) const {
    const int n = scenario_.num_robots();
    Policy straight = policy_;
    for (int id : tree_.decision_nodes()) {
      const BeliefNode& node = tree_.node(id);
      for (int i = 0; i < n; ++i) {
        if (!Contains(node.alive, i)) continue;
        const Eigen::Vector2d to =
            i == robot_ ? target_ : scenario_.destinations[heading[i]].position;
        straight.waypoint(node.decision_index, i) =
            NearestInDisc(PositionAt(scenario_, tree_, straight, id, i),
                          ReachRadius(scenario_, tree_, id, i), to);
      }
    }
    return straight.waypoints;
  }

  double Value(const double* u) const {
    return internal::EvaluatePolicy(scenario_, tree_, Apply(u), internal::EvaluateRequest{});
  }

  bool Evaluate(const double* u, double* cost, double* gradient) const override {
    if (Stopped() != StopCondition::Reason::kNone) return false;  // Ceres then ends the solve
    ++num_evaluations_;
    const int n = scenario_.num_robots();
    internal::EvaluateRequest request;
    request.gradient = gradient ? &direct_ : nullptr;
    *cost = -internal::EvaluatePolicy(scenario_, tree_, Apply(u), request);
    if (!gradient) return true;
    // A waypoint also moves every later waypoint of its robot (their discs are centred on it):
    // its total derivative adds its descendants', children before parents.
    const auto& decisions = tree_.decision_nodes();
    for (auto it = decisions.rbegin(); it != decisions.rend(); ++it) {
      const BeliefNode& node = tree_.node(*it);
      if (node.parent < 0) continue;
      const int parent = tree_.node(node.parent).decision_index;
      for (int i = 0; i < n; ++i) {
        if (!Contains(node.alive, i)) continue;
        direct_[static_cast<std::size_t>(parent) * n + i] +=
            direct_[static_cast<std::size_t>(node.decision_index) * n + i];
      }
    }
    for (int id : decisions) {
      const BeliefNode& node = tree_.node(id);
      for (int i = 0; i < n; ++i) {
        const std::size_t w = static_cast<std::size_t>(node.decision_index) * n + i;
        if (!Contains(node.alive, i) || slot_[w] < 0) continue;
        const Eigen::Vector2d g = -ReachRadius(scenario_, tree_, id, i) *
                                  internal::DiscPointJacobianTimes(Slot(u, slot_[w]), direct_[w]);
        gradient[2 * slot_[w]] = g.x();
        gradient[2 * slot_[w] + 1] = g.y();
      }
    }
    return true;
  }

  // Why the solves must stop, kNone to go on: checked at every evaluation and between solves,
  // and kept once seen.
  StopCondition::Reason Stopped() const {
    if (stopped_ == StopCondition::Reason::kNone) stopped_ = stop_.Check();
    return stopped_;
  }
  // The stop seen so far, without checking again (kNone: the solves ran to their end).
  StopCondition::Reason stop_seen() const { return stopped_; }
  std::int64_t num_evaluations() const { return num_evaluations_; }

 private:
  // visit(w, from, radius) for every alive robot's waypoint entry w, parents first, `from`
  // where the robot is by the waypoints set so far.
  template <typename Visit>
  void ForEachWaypoint(Visit&& visit) const {
    const int n = scenario_.num_robots();
    for (int id : tree_.decision_nodes()) {
      const BeliefNode& node = tree_.node(id);
      for (int i = 0; i < n; ++i) {
        if (!Contains(node.alive, i)) continue;
        visit(static_cast<std::size_t>(node.decision_index) * n + i,
              PositionAt(scenario_, tree_, policy_, id, i), ReachRadius(scenario_, tree_, id, i));
      }
    }
  }

  static Eigen::Vector2d Slot(const double* u, int s) { return {u[2 * s], u[2 * s + 1]}; }

  const Scenario& scenario_;
  const BeliefTree& tree_;
  int robot_;
  StopCondition stop_;
  Eigen::Vector2d target_;
  std::vector<int> slot_;  // per Policy::waypoints entry: its parameter pair, -1 for R's
  int num_slots_ = 0;
  mutable Policy policy_;                        // Ceres calls Evaluate from one thread
  mutable std::vector<Eigen::Vector2d> direct_;  // the evaluator's per-waypoint gradient
  // The first stop seen (once stopped, every later evaluation fails at once).
  mutable StopCondition::Reason stopped_ = StopCondition::Reason::kNone;
  mutable std::int64_t num_evaluations_ = 0;
};

// True when `other` has the same decision nodes as `tree` (the same knowledge states in the
// same order), so that its waypoints can start the toward solve.
bool SameShape(const BeliefTree& tree, const BeliefTree& other) {
  if (tree.num_decision_nodes() != other.num_decision_nodes() ||
      tree.num_robots() != other.num_robots()) {
    return false;
  }
  for (int d = 0; d < tree.num_decision_nodes(); ++d) {
    const BeliefNode& a = tree.node(tree.decision_nodes()[d]);
    const BeliefNode& b = other.node(other.decision_nodes()[d]);
    if (a.checkpoint != b.checkpoint || a.alive != b.alive || a.dead != b.dead || b.finishing != 0)
      return false;
  }
  return true;
}

}  // namespace

bool TowardOptions::IsValid(std::string* why) const {
  auto fail = [why](std::string message) {
    if (why) *why = std::move(message);
    return false;
  };
  if (max_iterations < 0)
    return fail(fmt::format("max_iterations = {}: must be >= 0", max_iterations));
  if (max_starts < 1) return fail(fmt::format("max_starts = {}: must be >= 1", max_starts));
  return true;
}

namespace {

// Starts: every combination of the other robots heading for a destination while few, else all
// of them heading for the same one; then the extra start.
std::vector<std::vector<Eigen::Vector2d>> Starts(const Scenario& scenario, const BeliefTree& tree,
                                                 int robot, const TowardObjective& objective,
                                                 const TowardOptions& toward) {
  const int n = scenario.num_robots(), m = scenario.num_destinations();
  std::vector<std::vector<Eigen::Vector2d>> starts;
  double combinations = std::pow(static_cast<double>(m), n - 1);
  std::vector<int> heading(n, 0);
  if (combinations <= toward.max_starts) {
    for (long c = 0; c < static_cast<long>(combinations); ++c) {
      long rest = c;
      for (int i = 0; i < n; ++i) {
        if (i == robot) continue;
        heading[i] = static_cast<int>(rest % m);
        rest /= m;
      }
      starts.push_back(objective.Straight(heading));
    }
  } else {
    for (int d = 0; d < m; ++d) {
      std::fill(heading.begin(), heading.end(), d);
      starts.push_back(objective.Straight(heading));
    }
  }
  if (toward.extra_start && SameShape(tree, toward.extra_start->tree) &&
      toward.extra_start->policy.waypoints.size() == starts.front().size()) {
    starts.push_back(toward.extra_start->policy.waypoints);
  }
  return starts;
}

constexpr internal::EnumNames<TowardTermination, 3> kTowardTerminationNames = {{
    {TowardTermination::kCompleted, "completed"},
    {TowardTermination::kTimeLimit, "time_limit"},
    {TowardTermination::kCancelled, "cancelled"},
}};
static_assert(internal::IsCompleteTable(kTowardTerminationNames));

}  // namespace

std::string_view ToString(TowardTermination termination) {
  return internal::NameOf(kTowardTerminationNames, termination);
}

PolicyTree TowardPolicy(const Scenario& scenario, int robot, int destination,
                        const BeliefTree::Options& options, const TowardOptions& toward,
                        TowardSummary* summary) {
  const auto start_time = std::chrono::steady_clock::now();
  if (std::string why; !toward.IsValid(&why)) {
    throw std::invalid_argument(fmt::format("TowardPolicy: TowardOptions: {}", why));
  }
  if (robot < 0 || robot >= scenario.num_robots() || destination < 0 ||
      destination >= scenario.num_destinations()) {
    throw std::invalid_argument(
        fmt::format("TowardPolicy: robot = {}, destination = {}: need 0 <= robot < {} and 0 <= "
                    "destination < {}",
                    robot, destination, scenario.num_robots(), scenario.num_destinations()));
  }
  PolicyTree result{BeliefTree::Build(scenario, options), {}};
  const BeliefTree& tree = result.tree;
  auto owned = std::make_unique<TowardObjective>(scenario, tree, robot, destination, toward.stop);
  TowardObjective* objective = owned.get();
  // Ceres owns the objective once there is something to optimise (it refuses 0 parameters).
  std::optional<ceres::GradientProblem> problem;
  if (objective->NumParameters() > 0) problem.emplace(owned.release());
  const std::vector<std::vector<Eigen::Vector2d>> starts =
      Starts(scenario, tree, robot, *objective, toward);

  ceres::GradientProblemSolver::Options solver;
  solver.max_num_iterations = toward.max_iterations;
  solver.function_tolerance = 1e-13;
  solver.gradient_tolerance = 1e-11;
  solver.parameter_tolerance = 1e-13;
  solver.logging_type = ceres::SILENT;
  std::vector<double> best;
  double best_value = -std::numeric_limits<double>::infinity();
  int num_solves = 0;
  for (const auto& start : starts) {
    std::vector<double> u = objective->ParametersFor(start);
    const double start_value = objective->Value(u.data());
    if (start_value > best_value) {
      best_value = start_value;
      best = u;
    }
    if (objective->Stopped() != StopCondition::Reason::kNone || u.empty()) continue;
    ++num_solves;
    ceres::GradientProblemSolver::Summary ceres_summary;
    ceres::Solve(solver, *problem, u.data(), &ceres_summary);
    const double value = objective->Value(u.data());
    if (value > best_value) {
      best_value = value;
      best = u;
    }
  }
  result.policy = objective->Apply(best.data());
  if (summary != nullptr) {
    const StopCondition::Reason stopped = objective->stop_seen();
    summary->termination =
        stopped == StopCondition::Reason::kCancelled  ? TowardTermination::kCancelled
        : stopped == StopCondition::Reason::kDeadline ? TowardTermination::kTimeLimit
                                                      : TowardTermination::kCompleted;
    summary->num_starts = static_cast<int>(starts.size());
    summary->num_solves = num_solves;
    summary->num_evaluations = objective->num_evaluations();
    summary->expected_reward = best_value;
    summary->seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time).count();
  }
  return result;
}

}  // namespace hedge

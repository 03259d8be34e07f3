#include "hedge/planner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include <ceres/ceres.h>
#include <fmt/format.h>

#include "evaluate_internal.h"
#include "hedge/assignment.h"

namespace hedge {
namespace internal {
namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// Waypoints are parameterised as w = p + R * sin(|u|) * u / |u|, p the robot's position at the
// node and R its reach: a smooth map of the whole plane onto the closed disc, so L-BFGS runs
// unconstrained and a waypoint on the circle (where the thesis' optima lie) is an interior
// critical point in u rather than a point at infinity.
Eigen::Vector2d DiscPoint(const Eigen::Vector2d& u) {
  const double r = u.norm();
  const double sinc = r < 1e-4 ? 1.0 - r * r / 6.0 : std::sin(r) / r;
  return sinc * u;
}

// Transposed Jacobian of DiscPoint times g (the Jacobian is symmetric).
Eigen::Vector2d DiscPointJacobianTimes(const Eigen::Vector2d& u, const Eigen::Vector2d& g) {
  const double r = u.norm();
  double sinc, radial;  // J = sinc * I + radial * u u^T
  if (r < 1e-4) {
    sinc = 1.0 - r * r / 6.0;
    radial = -1.0 / 3.0 + r * r / 30.0;
  } else {
    sinc = std::sin(r) / r;
    radial = (std::cos(r) - sinc) / (r * r);
  }
  return sinc * g + radial * u * u.dot(g);
}

// The inverse on the disc: the u with the smallest norm that maps to offset (|offset| <= 1).
Eigen::Vector2d DiscParameter(const Eigen::Vector2d& offset) {
  const double s = std::min(offset.norm(), 1.0);
  if (s < 1e-12) return offset;
  return offset * (std::asin(s) / s);
}

// The waypoints one continuous solve moves: (decision node, robot) pairs, parents first.
struct FreeWaypoints {
  std::vector<int> index;          // into Policy::waypoints
  std::vector<int> parent;         // position in this list of the same robot's previous waypoint, or -1
  std::vector<double> radius;      // reach radius
  std::vector<Eigen::Vector2d> origin;  // the robot's position when parent == -1 (its start)
};

FreeWaypoints FreeWaypointsOf(const Scenario& scenario, const BeliefTree& tree,
                              const std::vector<int>& robots) {
  const int n = scenario.num_robots();
  FreeWaypoints free;
  std::vector<int> slot(static_cast<std::size_t>(tree.num_decision_nodes()) * n, -1);
  for (int id : tree.decision_nodes()) {
    const BeliefNode& node = tree.node(id);
    for (int i : robots) {
      if (!Contains(node.alive, i)) continue;
      const int w = node.decision_index * n + i;
      slot[w] = static_cast<int>(free.index.size());
      free.index.push_back(w);
      free.radius.push_back(ReachRadius(scenario, tree, id, i));
      if (node.parent < 0) {
        free.parent.push_back(-1);
        free.origin.push_back(scenario.robots[i].start);
      } else {
        free.parent.push_back(slot[tree.node(node.parent).decision_index * n + i]);
        free.origin.push_back(Eigen::Vector2d::Zero());
      }
    }
  }
  return free;
}

// -E[reward] with the discrete choices fixed, as a function of the free waypoints' parameters.
class FixedChoiceObjective final : public ceres::FirstOrderFunction {
 public:
  FixedChoiceObjective(const Scenario& scenario, const BeliefTree& tree, const Policy& policy,
                       const Choices& choices, const FreeWaypoints& free)
      : scenario_(scenario), tree_(tree), policy_(policy), choices_(choices), free_(free) {}

  int NumParameters() const override { return 2 * static_cast<int>(free_.index.size()); }

  bool Evaluate(const double* parameters, double* cost, double* gradient) const override {
    SetWaypoints(parameters, &policy_);
    EvaluateRequest request;
    request.fixed = &choices_;
    request.gradient = gradient ? &dvalue_ : nullptr;
    *cost = -EvaluatePolicy(scenario_, tree_, policy_, request);
    if (!std::isfinite(*cost)) return false;
    if (gradient) {
      // Reverse accumulation: a waypoint moves every later waypoint of the same robot with it.
      const int count = static_cast<int>(free_.index.size());
      total_.assign(count, Eigen::Vector2d::Zero());
      for (int v = count - 1; v >= 0; --v) {
        total_[v] += dvalue_[free_.index[v]];
        if (free_.parent[v] >= 0) total_[free_.parent[v]] += total_[v];
        const Eigen::Vector2d u(parameters[2 * v], parameters[2 * v + 1]);
        const Eigen::Vector2d g = -free_.radius[v] * DiscPointJacobianTimes(u, total_[v]);
        gradient[2 * v] = g.x();
        gradient[2 * v + 1] = g.y();
      }
    }
    return true;
  }

  void SetWaypoints(const double* parameters, Policy* policy) const {
    for (std::size_t v = 0; v < free_.index.size(); ++v) {
      const Eigen::Vector2d base =
          free_.parent[v] < 0 ? free_.origin[v] : policy->waypoints[free_.index[free_.parent[v]]];
      const Eigen::Vector2d u(parameters[2 * v], parameters[2 * v + 1]);
      policy->waypoints[free_.index[v]] = base + free_.radius[v] * DiscPoint(u);
    }
  }

 private:
  const Scenario& scenario_;
  const BeliefTree& tree_;
  mutable Policy policy_;
  const Choices& choices_;
  const FreeWaypoints& free_;
  mutable std::vector<Eigen::Vector2d> dvalue_;
  mutable std::vector<Eigen::Vector2d> total_;
};

struct SolveStats {
  int solves = 0;
  int iterations = 0;
};

// Maximises the expected reward over `free` with `choices` held fixed, starting from `policy`
// (which it updates). Concave in the waypoints, so the local optimum L-BFGS finds is global.
double SolveFixedChoices(const Scenario& scenario, const BeliefTree& tree,
                         const Planner::Options& options, const Choices& choices,
                         const FreeWaypoints& free, Policy* policy, SolveStats* stats) {
  std::vector<double> parameters(2 * free.index.size());
  for (std::size_t v = 0; v < free.index.size(); ++v) {
    const Eigen::Vector2d base =
        free.parent[v] < 0 ? free.origin[v] : policy->waypoints[free.index[free.parent[v]]];
    const Eigen::Vector2d offset = (policy->waypoints[free.index[v]] - base) / free.radius[v];
    // Start just inside the circle: on it, the radial derivative vanishes and L-BFGS could not
    // leave the circle when the optimum is inside.
    const Eigen::Vector2d u = DiscParameter(offset * std::min(1.0, 0.98 / std::max(offset.norm(), 1e-300)));
    parameters[2 * v] = u.x();
    parameters[2 * v + 1] = u.y();
  }
  auto* objective = new FixedChoiceObjective(scenario, tree, *policy, choices, free);
  ceres::GradientProblem problem(objective);  // takes ownership
  ceres::GradientProblemSolver::Options solver_options;
  solver_options.line_search_direction_type = ceres::LBFGS;
  solver_options.max_num_iterations = options.max_lbfgs_iterations;
  solver_options.function_tolerance = options.function_tolerance;
  solver_options.gradient_tolerance = options.gradient_tolerance;
  solver_options.parameter_tolerance = 1e-14;
  solver_options.logging_type = ceres::SILENT;
  ceres::GradientProblemSolver::Summary summary;
  ceres::Solve(solver_options, problem, parameters.data(), &summary);
  objective->SetWaypoints(parameters.data(), policy);
  ++stats->solves;
  stats->iterations += static_cast<int>(summary.iterations.size());
  EvaluateRequest request;
  request.fixed = &choices;
  return EvaluatePolicy(scenario, tree, *policy, request);
}

// Outcomes in which `robot` is the lone survivor: there its destination is a free choice.
std::vector<int> LoneOutcomesOf(const BeliefTree& tree, int robot) {
  std::vector<int> lone;
  const auto& outcomes = tree.outcome_nodes();
  for (std::size_t o = 0; o < outcomes.size(); ++o) {
    const BeliefNode& node = tree.node(outcomes[o]);
    if (node.parent >= 0 && node.kind == NodeKind::kLoneSurvivor && Contains(node.alive, robot)) {
      lone.push_back(static_cast<int>(o));
    }
  }
  return lone;
}

// One robot's best waypoints with the choices of every outcome shared with others held fixed.
// Its own lone-survivor choices are enumerated when few, else taken from `choices` as given.
// Updates policy and choices; returns nothing (the caller re-evaluates).
void ImproveRobot(const Scenario& scenario, const BeliefTree& tree, const Planner::Options& options,
                  int robot, Choices* choices, Policy* policy, SolveStats* stats) {
  const int n = scenario.num_robots();
  const int m = scenario.num_destinations();
  const FreeWaypoints free = FreeWaypointsOf(scenario, tree, {robot});
  if (free.index.empty()) return;
  const std::vector<int> lone = LoneOutcomesOf(tree, robot);
  std::int64_t combinations = 1;
  for (std::size_t l = 0; l < lone.size() && combinations <= options.max_enumerated_choices; ++l) {
    combinations *= m;
  }
  if (combinations > options.max_enumerated_choices) {
    SolveFixedChoices(scenario, tree, options, *choices, free, policy, stats);
    return;
  }
  const Policy start = *policy;
  double best_value = -INFINITY;
  Policy best_policy = start;
  Choices best_choices = *choices;
  Choices trial = *choices;
  std::vector<int> digit(lone.size(), 0);
  for (std::int64_t c = 0; c < combinations; ++c) {
    for (std::size_t l = 0; l < lone.size(); ++l) trial.destination[lone[l] * n + robot] = digit[l];
    Policy candidate = start;
    const double value = SolveFixedChoices(scenario, tree, options, trial, free, &candidate, stats);
    if (value > best_value) {
      best_value = value;
      best_policy = std::move(candidate);
      best_choices = trial;
    }
    for (std::size_t l = 0; l < lone.size() && ++digit[l] == m; ++l) digit[l] = 0;
  }
  *policy = std::move(best_policy);
  *choices = std::move(best_choices);
}

// Candidate time-0 assignments (robot -> destination, -1 for none), best straight-line value
// first. Every injective map when few, else the optimal one and its single swaps.
std::vector<std::vector<int>> StartingAssignments(const Scenario& scenario, int max_starts) {
  const int n = scenario.num_robots();
  const int m = scenario.num_destinations();
  auto value_of = [&](const std::vector<int>& target) {
    double total = 0.0;
    for (int i = 0; i < n; ++i) {
      if (target[i] < 0) continue;
      const Robot& r = scenario.robots[i];
      const Destination& d = scenario.destinations[target[i]];
      total += d.reward - scenario.time_cost * (d.position - r.start).norm() / r.speed;
    }
    return total;
  };
  std::vector<std::vector<int>> maps;
  // Depth-first over injective maps with exactly min(n, m) assigned robots.
  const int assigned = std::min(n, m);
  std::vector<int> target(n, -1);
  std::vector<bool> used(m, false);
  constexpr std::size_t kMaxEnumerated = 5040;
  auto recurse = [&](auto&& self, int i, int count) -> void {
    if (maps.size() >= kMaxEnumerated) return;
    if (i == n) {
      if (count == assigned) maps.push_back(target);
      return;
    }
    if (n - i > assigned - count) self(self, i + 1, count);  // robot i may go unassigned
    for (int d = 0; d < m; ++d) {
      if (used[d]) continue;
      used[d] = true;
      target[i] = d;
      self(self, i + 1, count + 1);
      target[i] = -1;
      used[d] = false;
    }
  };
  recurse(recurse, 0, 0);
  std::stable_sort(maps.begin(), maps.end(), [&](const auto& a, const auto& b) {
    return value_of(a) > value_of(b);
  });
  if (static_cast<int>(maps.size()) > max_starts) maps.resize(max_starts);
  return maps;
}

}  // namespace
}  // namespace internal

std::string_view ToString(TerminationType type) {
  switch (type) {
    case TerminationType::kConverged: return "converged";
    case TerminationType::kNoConvergence: return "no_convergence";
    case TerminationType::kNothingToOptimise: return "nothing_to_optimise";
  }
  return "unknown";
}

TerminationType ParseTerminationType(std::string_view text) {
  for (TerminationType type : {TerminationType::kConverged, TerminationType::kNoConvergence,
                               TerminationType::kNothingToOptimise}) {
    if (ToString(type) == text) return type;
  }
  throw std::invalid_argument(fmt::format("unknown termination type '{}'", text));
}

bool Planner::Options::IsValid(std::string* why) const {
  auto fail = [&](std::string message) {
    if (why) *why = std::move(message);
    return false;
  };
  if (tree.max_decision_nodes < 1) {
    return fail(fmt::format("tree.max_decision_nodes = {}: must be >= 1", tree.max_decision_nodes));
  }
  if (max_enumerated_choices < 1) {
    return fail(fmt::format("max_enumerated_choices = {}: must be >= 1", max_enumerated_choices));
  }
  if (max_starts < 1) return fail(fmt::format("max_starts = {}: must be >= 1", max_starts));
  if (max_alternations < 1) {
    return fail(fmt::format("max_alternations = {}: must be >= 1", max_alternations));
  }
  if (max_lbfgs_iterations < 1) {
    return fail(fmt::format("max_lbfgs_iterations = {}: must be >= 1", max_lbfgs_iterations));
  }
  if (!(function_tolerance >= 0.0)) {
    return fail(fmt::format("function_tolerance = {}: must be >= 0", function_tolerance));
  }
  if (!(gradient_tolerance >= 0.0)) {
    return fail(fmt::format("gradient_tolerance = {}: must be >= 0", gradient_tolerance));
  }
  return true;
}

std::string Planner::Summary::BriefReport() const {
  return fmt::format("hedge: {}, expected reward {:.6f}, {} decision nodes, {} iterations, {:.3f} s",
                     ToString(termination), expected_reward, num_decision_nodes, iterations,
                     total_seconds);
}

std::string Planner::Summary::FullReport() const {
  return fmt::format(
      "Planner summary\n"
      "  termination          {}\n"
      "  message              {}\n"
      "  expected reward      {:.9f}\n"
      "  decision nodes       {}\n"
      "  waypoints            {}\n"
      "  starts               {}\n"
      "  alternations         {}\n"
      "  continuous solves    {}\n"
      "  L-BFGS iterations    {}\n"
      "  tree seconds         {:.6f}\n"
      "  solve seconds        {:.6f}\n"
      "  total seconds        {:.6f}\n",
      ToString(termination), message, expected_reward, num_decision_nodes, num_waypoints,
      num_starts, num_alternations, num_continuous_solves, iterations, tree_seconds,
      solve_seconds, total_seconds);
}

std::string UnsupportedReason(const Scenario& scenario) {
  const double last = scenario.CheckpointTime(scenario.num_checkpoints());
  for (const Robot& robot : scenario.robots) {
    for (const Destination& destination : scenario.destinations) {
      const double arrival = (destination.position - robot.start).norm() / robot.speed;
      if (arrival <= last) {
        return fmt::format(
            "robot {} can reach destination {} at time {} <= the last checkpoint {}: finishing "
            "before the last checkpoint (MODEL.md finish rules) is not supported yet",
            robot.name, destination.name, arrival, last);
      }
    }
  }
  return {};
}

Planner::Planner(Options options) : options_(std::move(options)) {
  std::string why;
  if (!options_.IsValid(&why)) throw std::invalid_argument("Planner::Options: " + why);
}

Planner::Plan Planner::Solve(const Scenario& scenario) const {
  using internal::Clock;
  const auto start_time = Clock::now();
  if (auto problems = scenario.Validate(); !problems.empty()) throw ScenarioError(problems);
  if (std::string reason = UnsupportedReason(scenario); !reason.empty()) {
    throw UnsupportedScenario(reason);
  }
  Plan plan{scenario, BeliefTree::Build(scenario, options_.tree), {}, {}, {}};
  const BeliefTree& tree = plan.tree;
  Summary& summary = plan.summary;
  summary.tree_seconds = internal::SecondsSince(start_time);
  summary.num_decision_nodes = tree.num_decision_nodes();
  for (int id : tree.decision_nodes()) summary.num_waypoints += Count(tree.node(id).alive);

  const auto solve_start = Clock::now();
  const int n = scenario.num_robots();
  const auto starts = internal::StartingAssignments(scenario, options_.max_starts);
  summary.num_starts = static_cast<int>(starts.size());
  if (tree.num_decision_nodes() == 0) {
    plan.policy = StraightPolicy(scenario, tree, std::vector<int>(n, 0));
    summary.termination = TerminationType::kNothingToOptimise;
    summary.message = "no decision node: every route is fixed at time 0";
    summary.num_starts = 0;
  } else {
    internal::SolveStats stats;
    double best = -INFINITY;
    bool all_converged = true;
    for (const std::vector<int>& assignment : starts) {
      // Robots the start leaves unassigned (more robots than destinations) head for the
      // destination nearest to them, just to have somewhere to start from.
      std::vector<int> target = assignment;
      for (int i = 0; i < n; ++i) {
        if (target[i] >= 0) continue;
        double nearest = INFINITY;
        for (int d = 0; d < scenario.num_destinations(); ++d) {
          const double distance = (scenario.destinations[d].position - scenario.robots[i].start).norm();
          if (distance < nearest) {
            nearest = distance;
            target[i] = d;
          }
        }
      }
      Policy policy = StraightPolicy(scenario, tree, target);
      internal::Choices choices;
      internal::EvaluateRequest derive;
      derive.chosen = &choices;
      double value = internal::EvaluatePolicy(scenario, tree, policy, derive);
      // The first round holds the start's assignment wherever several robots survive to the
      // end, so that every starting assignment is really explored (exact for two robots).
      const auto& outcomes = tree.outcome_nodes();
      for (std::size_t o = 0; o < outcomes.size(); ++o) {
        const BeliefNode& node = tree.node(outcomes[o]);
        if (node.kind != NodeKind::kFinal) continue;
        for (int i = 0; i < n; ++i) {
          if (Contains(node.alive, i)) choices.destination[o * n + i] = assignment[i];
        }
      }
      bool converged = false;
      for (int round = 0; round < options_.max_alternations; ++round) {
        ++summary.num_alternations;
        for (int i = 0; i < n; ++i) {
          internal::ImproveRobot(scenario, tree, options_, i, &choices, &policy, &stats);
        }
        const double improved = internal::EvaluatePolicy(scenario, tree, policy, derive);
        if (round > 0 && improved <= value + 1e-12 * std::max(1.0, std::abs(value))) {
          value = std::max(value, improved);
          converged = true;
          break;
        }
        value = improved;
      }
      all_converged = all_converged && converged;
      if (value > best) {
        best = value;
        plan.policy = std::move(policy);
      }
    }
    summary.num_continuous_solves = stats.solves;
    summary.iterations = stats.iterations;
    summary.termination =
        all_converged ? TerminationType::kConverged : TerminationType::kNoConvergence;
    summary.message = all_converged
                          ? fmt::format("every one of {} starts reached a fixed point of its "
                                        "discrete choices",
                                        starts.size())
                          : fmt::format("some start hit max_alternations = {}; best plan kept",
                                        options_.max_alternations);
  }
  summary.solve_seconds = internal::SecondsSince(solve_start);
  plan.evaluation = Evaluate(scenario, tree, plan.policy);
  summary.expected_reward = plan.evaluation.expected_reward;
  summary.total_seconds = internal::SecondsSince(start_time);
  return plan;
}

}  // namespace hedge

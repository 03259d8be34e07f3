#include "hedge/planner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <numeric>
#include <functional>
#include <stdexcept>
#include <thread>

#include <ceres/ceres.h>
#include <fmt/format.h>

#include "model/evaluate_internal.h"
#include "hedge/assignment.h"
#include "hedge/baselines.h"

namespace hedge {
namespace internal {
namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// Calls body(0..count-1) on up to `threads` threads, index i on thread i % threads.
void ParallelFor(int count, int threads, const std::function<void(int)>& body) {
  threads = std::max(1, std::min(threads, count));
  if (threads == 1) {
    for (int i = 0; i < count; ++i) body(i);
    return;
  }
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) {
    pool.emplace_back([&, t] {
      for (int i = t; i < count; i += threads) body(i);
    });
  }
  for (std::thread& thread : pool) thread.join();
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
  // |destination - waypoint of var| <= radius, for finish orders one step below.
  struct FinishReach {
    int var;
    Eigen::Vector2d destination;
    double radius;
  };
  std::vector<FinishReach> finish_reach;
};

// Weight of the finish-reach penalty, large against any probability-weighted reward gradient,
// so that violations after a solve are tiny and Repair can remove them.
constexpr double kFinishPenalty = 1e8;

// The subtree a search re-plans, with where the robots are at its root fixed (the whole tree
// at the root): its decision nodes, parents first, and its outcomes (indices into
// tree.outcome_nodes()), so that the loops over it cost in proportion to its size (what is
// left of whole-tree work is copying the policy and clearing index vectors).
struct Scope {
  std::vector<int> decision_nodes;
  std::vector<int> outcomes;
};

Scope ScopeOf(const BeliefTree& tree, int root) {
  Scope scope;
  if (root == 0) {
    scope.decision_nodes = tree.decision_nodes();
    scope.outcomes.resize(tree.outcome_nodes().size());
    std::iota(scope.outcomes.begin(), scope.outcomes.end(), 0);
    return scope;
  }
  // Breadth-first from the root visits ids in increasing order (the tree's ids are
  // breadth-first), so parents come first and outcome indices ascend.
  const auto& outcomes = tree.outcome_nodes();
  std::vector<int> queue = {root};
  for (std::size_t q = 0; q < queue.size(); ++q) {
    const BeliefNode& node = tree.node(queue[q]);
    if (node.kind == NodeKind::kDecision) {
      scope.decision_nodes.push_back(node.id);
      for (int c = node.first_child; c < node.first_child + node.num_children; ++c) queue.push_back(c);
    } else if (const auto it = std::lower_bound(outcomes.begin(), outcomes.end(), node.id);
               it != outcomes.end() && *it == node.id) {
      scope.outcomes.push_back(static_cast<int>(it - outcomes.begin()));
    }
  }
  return scope;
}

FreeWaypoints FreeWaypointsOf(const Scenario& scenario, const BeliefTree& tree,
                              const Policy& policy, const std::vector<int>& robots,
                              const Scope& scope) {
  const int n = scenario.num_robots();
  FreeWaypoints free;
  std::vector<int> slot(static_cast<std::size_t>(tree.num_decision_nodes()) * n, -1);
  for (int id : scope.decision_nodes) {
    const BeliefNode& node = tree.node(id);
    for (int i : robots) {
      // A finisher's entry is its destination: nothing to optimise.
      if (!Contains(node.alive, i) || Contains(node.finishing, i)) continue;
      const int w = node.decision_index * n + i;
      slot[w] = static_cast<int>(free.index.size());
      free.index.push_back(w);
      free.radius.push_back(ReachRadius(scenario, tree, id, i));
      const int parent = node.parent < 0 ? -1 : slot[tree.node(node.parent).decision_index * n + i];
      free.parent.push_back(parent);
      // Outside the scope the robot's position at the node is fixed.
      free.origin.push_back(parent < 0 ? PositionAt(scenario, tree, policy, id, i)
                                       : Eigen::Vector2d::Zero());
    }
    // A finish order needs its destination within reach of where the finisher is at the node,
    // which is its parent's waypoint: a constraint on that waypoint, kept by a penalty.
    if (node.parent < 0) continue;
    for (int i : robots) {
      if (!Contains(node.finishing, i)) continue;
      const int w = tree.node(node.parent).decision_index * n + i;
      if (slot[w] < 0) continue;
      free.finish_reach.push_back({slot[w], scenario.destinations[tree.FinishDestination(id, i)].position,
                                   ReachRadius(scenario, tree, id, i)});
    }
  }
  return free;
}

// Calls visit(node, robot, destination, report) for every survivor of every outcome in the
// scope that `choices` sends somewhere, with its chance of reporting from where `policy`
// has it: the lone survivors' report checkpoints the surrogate freezes.
template <typename Visit>
void ForEachOutcomeReport(const Scenario& scenario, const BeliefTree& tree, const Policy& policy,
                          const Choices& choices, const Scope& scope, Visit&& visit) {
  const int n = scenario.num_robots();
  const auto& outcomes = tree.outcome_nodes();
  for (const int o : scope.outcomes) {
    const BeliefNode& node = tree.node(outcomes[o]);
    for (int i = 0; i < n; ++i) {
      const int d = choices.destination[o * n + i];
      if (!Contains(node.alive, i) || d < 0) continue;
      const Eigen::Vector2d x = PositionAt(scenario, tree, policy, node.id, i);
      const double arrival = node.time + (scenario.destinations[d].position - x).norm() / scenario.robots[i].speed;
      visit(node, i, d, ReportProbability(scenario, i, node.checkpoint, arrival));
    }
  }
}

// One term of the expected reward with the discrete choices fixed, as it depends on a free
// waypoint x: -weight * |destination - x| (plus a constant). The weight is probability times
// chance of reporting times c / v.
struct Term {
  int var;
  Eigen::Vector2d destination;
  double weight;
  double constant;  // probability * report * (M_d - c * tau_j): the term's value at distance 0
};

// The terms of the free waypoints, with each lone survivor's report checkpoint frozen at the
// one its current position gives: the surrogate is then a weighted sum of distances, concave,
// and exact wherever the report checkpoint does not change (the alternation re-derives it).
std::vector<Term> TermsOf(const Scenario& scenario, const BeliefTree& tree, const Policy& policy,
                          const Choices& choices, const FreeWaypoints& free, const Scope& scope) {
  const int n = scenario.num_robots();
  std::vector<int> slot(policy.waypoints.size(), -1);
  for (std::size_t v = 0; v < free.index.size(); ++v) slot[free.index[v]] = static_cast<int>(v);
  std::vector<Term> terms;
  auto add = [&](const BeliefNode& node, int i, int d, double report) {
    if (node.parent < 0 || d < 0) return;
    const int v = slot[static_cast<std::size_t>(tree.node(node.parent).decision_index) * n + i];
    if (v < 0) return;
    const double weight = node.probability * report * scenario.time_cost / scenario.robots[i].speed;
    const double constant =
        node.probability * report * (scenario.destinations[d].reward - scenario.time_cost * node.time);
    if (weight > 0.0) terms.push_back({v, scenario.destinations[d].position, weight, constant});
  };
  ForEachOutcomeReport(scenario, tree, policy, choices, scope, add);
  for (int id : scope.decision_nodes) {
    const BeliefNode& node = tree.node(id);
    for (int i = 0; i < n; ++i) {
      if (!Contains(node.finishing, i)) continue;
      add(node, i, tree.FinishDestination(id, i),
          scenario.SurvivalProbability(i, node.checkpoint, node.checkpoint + 1));
    }
  }
  return terms;
}

// Each survivor's chance of reporting at every outcome under `choices`, as TermsOf freezes it:
// with the choices, these fix every term of the surrogate, so when neither changes over an
// alternation round the next round would solve the same problems again.
std::vector<double> ReportsOf(const Scenario& scenario, const BeliefTree& tree, const Policy& policy,
                              const Choices& choices, const Scope& scope) {
  std::vector<double> reports;
  ForEachOutcomeReport(scenario, tree, policy, choices, scope,
                       [&](const BeliefNode&, int, int, double report) { reports.push_back(report); });
  return reports;
}

// The weighted distance sum of TermsOf (to minimise) as a function of the free waypoints'
// disc parameters, with the finish-reach penalty.
class FixedChoiceObjective final : public ceres::FirstOrderFunction {
 public:
  FixedChoiceObjective(const FreeWaypoints& free, std::vector<Term> terms)
      : free_(free), terms_(std::move(terms)), x_(free.index.size()), dx_(free.index.size()),
        scale_(free.index.size(), 0.0) {
    // Diagonal preconditioning: a waypoint moves every later waypoint of its robot, so the
    // curvature in its parameters grows with the weight of all the terms below it (times its
    // reach). Scaling each by the square root of that weight evens the curvatures out for
    // L-BFGS (four robots, eight checkpoints: 8,142 iterations in all instead of 255,212).
    for (const Term& term : terms_) scale_[term.var] += term.weight;
    for (int v = static_cast<int>(free.index.size()) - 1; v >= 0; --v) {
      if (free.parent[v] >= 0) scale_[free.parent[v]] += scale_[v];
    }
    double top = 0.0;
    for (std::size_t v = 0; v < scale_.size(); ++v) top = std::max(top, scale_[v] * free.radius[v]);
    for (std::size_t v = 0; v < scale_.size(); ++v) {
      // Waypoints that carry no weight keep a small, nonzero scale.
      scale_[v] = top > 0.0 ? std::sqrt(std::max(scale_[v] * free.radius[v] / top, 1e-12)) : 1.0;
    }
  }
  // Parameters are the disc parameters u times scale(v).
  double scale(int v) const { return scale_[v]; }

  int NumParameters() const override { return 2 * static_cast<int>(free_.index.size()); }

  // The expected reward of the free waypoints' terms at positions x (the rest of the tree adds
  // a constant): comparable between choices for the same waypoints.
  double Value(const std::vector<Eigen::Vector2d>& x) const {
    double value = 0.0;
    for (const Term& term : terms_) {
      value += term.constant - term.weight * (x[term.var] - term.destination).norm();
    }
    return value;
  }

  bool Evaluate(const double* parameters, double* cost, double* gradient) const override {
    Positions(parameters, &x_);
    *cost = 0.0;
    std::fill(dx_.begin(), dx_.end(), Eigen::Vector2d::Zero());
    for (const Term& term : terms_) {
      const Eigen::Vector2d delta = x_[term.var] - term.destination;
      const double distance = delta.norm();
      *cost += term.weight * distance;
      if (distance > 0.0) dx_[term.var] += (term.weight / distance) * delta;
    }
    for (const FreeWaypoints::FinishReach& reach : free_.finish_reach) {
      const Eigen::Vector2d delta = x_[reach.var] - reach.destination;
      const double excess = delta.norm() - reach.radius;
      if (excess <= 0.0) continue;
      *cost += kFinishPenalty * excess * excess;
      dx_[reach.var] += 2.0 * kFinishPenalty * excess * delta.normalized();
    }
    if (!std::isfinite(*cost)) return false;
    if (gradient) {
      // Reverse accumulation: a waypoint moves every later waypoint of the same robot with it.
      for (int v = static_cast<int>(free_.index.size()) - 1; v >= 0; --v) {
        if (free_.parent[v] >= 0) dx_[free_.parent[v]] += dx_[v];
        const Eigen::Vector2d u = Eigen::Vector2d(parameters[2 * v], parameters[2 * v + 1]) / scale_[v];
        const Eigen::Vector2d g = (free_.radius[v] / scale_[v]) * DiscPointJacobianTimes(u, dx_[v]);
        gradient[2 * v] = g.x();
        gradient[2 * v + 1] = g.y();
      }
    }
    return true;
  }

  void Positions(const double* parameters, std::vector<Eigen::Vector2d>* x) const {
    for (std::size_t v = 0; v < free_.index.size(); ++v) {
      const Eigen::Vector2d base = free_.parent[v] < 0 ? free_.origin[v] : (*x)[free_.parent[v]];
      const Eigen::Vector2d u = Eigen::Vector2d(parameters[2 * v], parameters[2 * v + 1]) / scale_[v];
      (*x)[v] = base + free_.radius[v] * DiscPoint(u);
    }
  }

 private:
  const FreeWaypoints& free_;
  const std::vector<Term> terms_;
  mutable std::vector<Eigen::Vector2d> x_;
  mutable std::vector<Eigen::Vector2d> dx_;
  std::vector<double> scale_;
};

struct SolveStats {
  int solves = 0;
  int iterations = 0;
  // Solves that stopped before converging (max_lbfgs_iterations, or a failed line search).
  int unconverged = 0;
  // The search stops starting new work past this time (Options::max_solve_seconds).
  Clock::time_point deadline = Clock::time_point::max();
  bool OutOfTime() const { return Clock::now() > deadline; }
};

// Maximises the expected reward over `free` with `choices` held fixed, starting from `policy`
// (which it updates). Concave in the waypoints, so the local optimum L-BFGS finds is global.
// Returns the value of the free waypoints' terms (TermsOf), not of the whole tree.
double SolveFixedChoices(const Scenario& scenario, const BeliefTree& tree,
                         const Planner::Options& options, const Choices& choices,
                         const FreeWaypoints& free, const Scope& scope, Policy* policy,
                         SolveStats* stats) {
  auto* objective = new FixedChoiceObjective(free, TermsOf(scenario, tree, *policy, choices, free, scope));
  ceres::GradientProblem problem(objective);  // takes ownership
  std::vector<double> parameters(2 * free.index.size());
  for (std::size_t v = 0; v < free.index.size(); ++v) {
    const Eigen::Vector2d base =
        free.parent[v] < 0 ? free.origin[v] : policy->waypoints[free.index[free.parent[v]]];
    const Eigen::Vector2d offset = (policy->waypoints[free.index[v]] - base) / free.radius[v];
    // Start just inside the circle: on it, the radial derivative vanishes and L-BFGS could not
    // leave the circle when the optimum is inside.
    const Eigen::Vector2d u = DiscParameter(offset * std::min(1.0, 0.98 / std::max(offset.norm(), 1e-300)));
    parameters[2 * v] = u.x() * objective->scale(v);
    parameters[2 * v + 1] = u.y() * objective->scale(v);
  }
  ceres::GradientProblemSolver::Options solver_options;
  solver_options.line_search_direction_type = ceres::LBFGS;
  solver_options.max_num_iterations = options.max_lbfgs_iterations;
  solver_options.function_tolerance = options.function_tolerance;
  solver_options.gradient_tolerance = options.gradient_tolerance;
  solver_options.parameter_tolerance = 1e-14;
  solver_options.logging_type = ceres::SILENT;
  ceres::GradientProblemSolver::Summary summary;
  ceres::Solve(solver_options, problem, parameters.data(), &summary);
  std::vector<Eigen::Vector2d> x(free.index.size());
  objective->Positions(parameters.data(), &x);
  for (std::size_t v = 0; v < free.index.size(); ++v) policy->waypoints[free.index[v]] = x[v];
  ++stats->solves;
  stats->iterations += static_cast<int>(summary.iterations.size());
  if (summary.termination_type != ceres::CONVERGENCE) ++stats->unconverged;
  return objective->Value(x);
}

// Outcomes in the scope in which `robot` is the lone survivor: there its destination is a free
// choice among the open ones.
std::vector<int> LoneOutcomesOf(const BeliefTree& tree, int robot, const Scope& scope) {
  std::vector<int> lone;
  const auto& outcomes = tree.outcome_nodes();
  for (const int o : scope.outcomes) {
    const BeliefNode& node = tree.node(outcomes[o]);
    if (node.parent >= 0 && node.kind == NodeKind::kLoneSurvivor &&
        Contains(node.alive, robot) && tree.OpenDestinations(node.id) != 0) {
      lone.push_back(o);
    }
  }
  return lone;
}

// One robot's best waypoints with the choices of every outcome shared with others held fixed.
// Its own lone-survivor choices are enumerated when few, else taken from `choices` as given.
// Updates policy and choices; returns nothing (the caller re-evaluates).
void ImproveRobot(const Scenario& scenario, const BeliefTree& tree, const Planner::Options& options,
                  int robot, const Scope& scope, Choices* choices, Policy* policy,
                  SolveStats* stats) {
  const int n = scenario.num_robots();
  const FreeWaypoints free = FreeWaypointsOf(scenario, tree, *policy, {robot}, scope);
  if (free.index.empty()) return;
  const std::vector<int> lone = LoneOutcomesOf(tree, robot, scope);
  // Each lone outcome's choices: its open destinations.
  std::vector<std::vector<int>> open(lone.size());
  std::int64_t combinations = 1;
  for (std::size_t l = 0; l < lone.size(); ++l) {
    const DestinationSet set = tree.OpenDestinations(tree.outcome_nodes()[lone[l]]);
    for (int d = 0; d < scenario.num_destinations(); ++d) {
      if (Contains(set, d)) open[l].push_back(d);
    }
    if (scenario.robots_may_idle) open[l].push_back(-1);  // idling is a choice too
    if (combinations <= options.max_enumerated_choices) {
      combinations *= static_cast<std::int64_t>(open[l].size());
    }
  }
  if (combinations > options.max_enumerated_choices) {
    SolveFixedChoices(scenario, tree, options, *choices, free, scope, policy, stats);
    return;
  }
  const Policy start = *policy;
  double best_value = -INFINITY;
  Policy best_policy = start;
  Choices best_choices = *choices;
  Choices trial = *choices;
  std::vector<int> digit(lone.size(), 0);
  for (std::int64_t c = 0; c < combinations; ++c) {
    for (std::size_t l = 0; l < lone.size(); ++l) {
      trial.destination[lone[l] * n + robot] = open[l][digit[l]];
    }
    Policy candidate = start;
    const double value = SolveFixedChoices(scenario, tree, options, trial, free, scope, &candidate, stats);
    if (value > best_value) {
      best_value = value;
      best_policy = std::move(candidate);
      best_choices = trial;
    }
    for (std::size_t l = 0; l < lone.size() && ++digit[l] == static_cast<int>(open[l].size()); ++l) {
      digit[l] = 0;
    }
  }
  *policy = std::move(best_policy);
  *choices = std::move(best_choices);
}

// Candidate time-0 assignments (robot -> destination, -1 for none), best straight-line value
// first. Every injective map when few, else the optimal one and its single swaps.
std::vector<std::vector<int>> CandidateAssignments(const Scenario& scenario, RobotSet robots,
                                                   const std::vector<Eigen::Vector2d>& positions,
                                                   DestinationSet open, int max_count) {
  const int n = scenario.num_robots();
  std::vector<int> members, columns;
  for (int i = 0; i < n; ++i) if (Contains(robots, i)) members.push_back(i);
  for (int d = 0; d < scenario.num_destinations(); ++d) if (Contains(open, d)) columns.push_back(d);
  auto value_of = [&](const std::vector<int>& target) {
    double total = 0.0;
    for (int i : members) {
      if (target[i] < 0) continue;
      const Destination& d = scenario.destinations[target[i]];
      total += d.reward - scenario.time_cost * (d.position - positions[i]).norm() / scenario.robots[i].speed;
    }
    return total;
  };
  std::vector<std::vector<int>> maps;
  // Depth-first over injective maps with exactly min(#robots, #open) assigned robots.
  const int r = static_cast<int>(members.size());
  const int assigned = std::min<int>(r, static_cast<int>(columns.size()));
  std::vector<int> target(n, -1);
  std::vector<bool> used(columns.size(), false);
  constexpr std::size_t kMaxEnumerated = 5040;
  auto recurse = [&](auto&& self, int k, int count) -> void {
    if (maps.size() >= kMaxEnumerated) return;
    if (k == r) {
      if (count == assigned) maps.push_back(target);
      return;
    }
    if (r - k > assigned - count) self(self, k + 1, count);  // this robot may go unassigned
    for (std::size_t c = 0; c < columns.size(); ++c) {
      if (used[c]) continue;
      used[c] = true;
      target[members[k]] = columns[c];
      self(self, k + 1, count + 1);
      target[members[k]] = -1;
      used[c] = false;
    }
  };
  recurse(recurse, 0, 0);
  std::stable_sort(maps.begin(), maps.end(), [&](const auto& a, const auto& b) {
    return value_of(a) > value_of(b);
  });
  if (static_cast<int>(maps.size()) > max_count) maps.resize(max_count);
  return maps;
}

// The survivor sets along the path from the root to `node`: the same knowledge state in two
// trees built with different finish orders has the same key.
std::vector<RobotSet> KeyOf(const BeliefTree& tree, int node) {
  std::vector<RobotSet> key;
  for (int id = node; tree.node(id).parent >= 0; id = tree.node(id).parent) {
    const BeliefNode& child = tree.node(id);
    key.push_back(child.alive | (child.finished & ~tree.node(child.parent).finished));
  }
  std::reverse(key.begin(), key.end());
  return key;
}

using OrdersByKey = std::map<std::vector<RobotSet>, std::vector<FinishOrder>>;

OrdersByKey OrdersOf(const BeliefTree& tree) {
  OrdersByKey orders;
  for (int id : tree.decision_nodes()) {
    const BeliefNode& node = tree.node(id);
    if (node.finishing == 0) continue;
    auto& list = orders[KeyOf(tree, id)];
    for (int i = 0; i < tree.num_robots(); ++i) {
      if (Contains(node.finishing, i)) list.push_back({i, tree.FinishDestination(id, i)});
    }
  }
  return orders;
}

// Makes the policy drivable after a continuous solve: top-down, each waypoint is moved into its
// reach disc and into reach of every destination its robot is sent to finish at one step
// below (alternating projections onto the discs). False if some finish order cannot be kept.
bool Repair(const Scenario& scenario, const BeliefTree& tree, const Scope& scope, Policy* policy) {
  const int n = scenario.num_robots();
  struct Disc {
    Eigen::Vector2d center;
    double radius;
  };
  std::vector<Disc> discs;
  for (int id : scope.decision_nodes) {
    const BeliefNode& node = tree.node(id);
    for (int i = 0; i < n; ++i) {
      if (!Contains(node.alive, i) || Contains(node.finishing, i)) continue;
      discs = {{PositionAt(scenario, tree, *policy, id, i), ReachRadius(scenario, tree, id, i)}};
      for (int c = node.first_child; c < node.first_child + node.num_children; ++c) {
        if (tree.node(c).kind == NodeKind::kDecision && Contains(tree.node(c).finishing, i)) {
          discs.push_back({scenario.destinations[tree.FinishDestination(c, i)].position,
                           ReachRadius(scenario, tree, c, i)});
        }
      }
      Eigen::Vector2d& w = policy->waypoint(node.decision_index, i);
      for (int sweep = 0; sweep < 200; ++sweep) {
        bool inside = true;
        for (const Disc& disc : discs) {
          const Eigen::Vector2d delta = w - disc.center;
          const double distance = delta.norm();
          // Within rounding counts as inside: a projection lands there, not always on or
          // inside the circle, and would otherwise be repeated every sweep.
          if (distance > disc.radius + ReachTolerance(w, disc.center)) {
            inside = false;
            w = disc.center + delta * (disc.radius / distance);
          }
        }
        if (inside) break;
      }
      for (const Disc& disc : discs) {
        if ((w - disc.center).norm() > disc.radius + ReachTolerance(w, disc.center)) return false;
      }
    }
  }
  return true;
}

// Rebuilds the tree with `orders` (dropping any that is out of reach), carrying over the
// waypoints of every knowledge state that both trees have.
PolicyTree Rebuild(const Scenario& scenario, const Planner::Options& options, const PolicyTree& from,
                   const OrdersByKey& orders) {
  std::map<std::vector<RobotSet>, int> old_nodes;
  for (int id : from.tree.decision_nodes()) old_nodes[KeyOf(from.tree, id)] = id;
  return BuildPolicy(
      scenario, options.tree,
      [&](const BeliefTree& tree, const BeliefNode& node,
          const std::vector<Eigen::Vector2d>& positions, std::vector<Move>& moves) {
        const std::vector<RobotSet> key = KeyOf(tree, node.id);
        const auto old = old_nodes.find(key);
        const auto wanted = orders.find(key);
        DestinationSet taken = node.closed;
        for (int i = 0; i < tree.num_robots(); ++i) {
          if (!Contains(node.alive, i)) continue;
          const double radius = ReachRadius(scenario, tree, node.id, i);
          Eigen::Vector2d target = positions[i];
          if (old != old_nodes.end() && Contains(from.tree.node(old->second).alive, i)) {
            target = from.policy.waypoint(from.tree.node(old->second).decision_index, i);
          }
          const Eigen::Vector2d step = target - positions[i];
          moves[i].waypoint = step.norm() <= radius ? target : Eigen::Vector2d(positions[i] + step * (radius / step.norm()));
          if (wanted == orders.end()) continue;
          for (const FinishOrder& order : wanted->second) {
            if (order.robot != i || Contains(taken, order.destination)) continue;
            if ((scenario.destinations[order.destination].position - positions[i]).norm() <= radius) {
              moves[i].finish_destination = order.destination;
              taken |= DestinationSet{1} << order.destination;
            }
          }
        }
      });
}

// Alternates "fix the discrete choices, optimise the waypoints, re-derive the choices" on a
// fixed tree until the expected reward stops increasing. `held`, when given, is the time-0
// assignment held wherever several robots survive to the end in the first round. Only the
// waypoints in `scope` move. Returns the expected reward of the (drivable) result counted over
// the scope: the whole expected reward when the scope is the whole tree.
double Alternate(const Scenario& scenario, const Planner::Options& options,
                 const std::vector<int>* held, const BeliefTree& tree, Policy* policy,
                 SolveStats* stats, int* rounds, bool* converged, const Scope& scope) {
  const int n = scenario.num_robots();
  Choices choices;
  EvaluateRequest derive;
  derive.chosen = &choices;
  derive.only_decision_nodes = &scope.decision_nodes;
  derive.only_outcomes = &scope.outcomes;
  double value = EvaluatePolicy(scenario, tree, *policy, derive);
  // Holding an assignment in the first round may lose value; the start itself is kept if
  // nothing beats it.
  const Policy start = *policy;
  const double start_value = value;
  if (held) {
    const auto& outcomes = tree.outcome_nodes();
    for (const int o : scope.outcomes) {
      const BeliefNode& node = tree.node(outcomes[o]);
      if (node.kind != NodeKind::kFinal) continue;
      bool usable = true;  // the held destinations must be open and given to survivors only
      for (int i = 0; i < n; ++i) {
        if (Contains(node.alive, i) && (*held)[i] >= 0) usable = usable && !Contains(node.closed, (*held)[i]);
      }
      if (!usable) continue;
      for (int i = 0; i < n; ++i) {
        if (Contains(node.alive, i)) choices.destination[o * n + i] = (*held)[i];
      }
    }
  }
  *converged = false;
  for (int round = 0; round < options.max_alternations && !stats->OutOfTime(); ++round) {
    ++*rounds;
    Policy before = *policy;
    const int unconverged_before = stats->unconverged;
    for (int i = 0; i < n; ++i) {
      ImproveRobot(scenario, tree, options, i, scope, &choices, policy, stats);
    }
    // The problems this round solved: the choices as used (enumeration may have changed them)
    // and the report chances at the positions each robot's solve started from.
    const Choices used = choices;
    const std::vector<double> used_reports = ReportsOf(scenario, tree, before, used, scope);
    if (!Repair(scenario, tree, scope, policy)) {
      *policy = std::move(before);  // keep the drivable policy
      *converged = true;
      break;
    }
    const double improved = EvaluatePolicy(scenario, tree, *policy, derive);
    // Only a fixed point if the solves reached their optima: a solve cut short would go on
    // from where it stopped.
    const bool same_problems = stats->unconverged == unconverged_before &&
                               choices.destination == used.destination &&
                               ReportsOf(scenario, tree, *policy, choices, scope) == used_reports;
    if (improved < value && !held) {
      *policy = std::move(before);
      EvaluatePolicy(scenario, tree, *policy, derive);
      *converged = true;
      break;
    }
    const bool stalled = improved <= value + 1e-12 * std::max(1.0, std::abs(value));
    value = improved;
    if ((round > 0 && stalled) || same_problems) {
      *converged = true;
      break;
    }
    held = nullptr;
  }
  // `value` is always the current policy's: every exit above either evaluated it last or
  // restored the policy it had evaluated.
  if (value < start_value) {
    *policy = start;
    return start_value;
  }
  return value;
}

// Re-plans one subtree at a time from fresh starts: for every decision node (below the root)
// and each of its best few assignments of the alive robots, every robot in the subtree heads
// straight for its destination, the subtree alone is alternated (where the robots are at its
// root stays fixed), and the result is kept if the whole plan improves. This finds discrete
// choices deep in the tree that alternating from the root's starts does not reach.
constexpr double kMinSubtreeGain = 1e-8;  // relative

double SearchSubtrees(const Scenario& scenario, const Planner::Options& options, PolicyTree* pt,
                      double value, SolveStats* stats, int* rounds) {
  const int n = scenario.num_robots();
  const BeliefTree& tree = pt->tree;
  std::vector<Eigen::Vector2d> positions(n, Eigen::Vector2d::Zero());
  // A restart only needs to find which choices win; alternation without enumeration does that
  // cheaply, and the final alternation over the whole tree polishes.
  Planner::Options quick = options;
  quick.max_enumerated_choices = 1;
  quick.max_alternations = std::min(options.max_alternations, 4);
  quick.function_tolerance = std::max(options.function_tolerance, 1e-9);
  quick.gradient_tolerance = std::max(options.gradient_tolerance, 1e-8);
  for (int pass = 0; pass < options.max_subtree_passes; ++pass) {
    bool improved = false;
    for (int id : tree.decision_nodes()) {
      if (stats->OutOfTime()) return value;
      const BeliefNode& node = tree.node(id);
      if (node.parent < 0 || node.probability <= 0.0) continue;
      for (int i = 0; i < n; ++i) {
        if (Contains(node.alive, i)) positions[i] = PositionAt(scenario, tree, pt->policy, id, i);
      }
      const Scope scope = ScopeOf(tree, id);
      // Outside the subtree nothing changes: the whole plan's value is the rest's plus the
      // subtree's, and only the subtree is evaluated again.
      EvaluateRequest inside;
      inside.only_decision_nodes = &scope.decision_nodes;
      inside.only_outcomes = &scope.outcomes;
      const double rest = value - EvaluatePolicy(scenario, tree, pt->policy, inside);
      const std::vector<std::vector<int>> targets = CandidateAssignments(
          scenario, node.alive, positions, tree.OpenDestinations(id), options.max_subtree_starts);
      // Candidates restart from the same plan, in parallel; the best one (lowest index on ties)
      // is kept, so the result does not depend on the number of threads.
      std::vector<Policy> candidates(targets.size(), pt->policy);
      std::vector<double> values(targets.size(), -INFINITY);
      std::vector<SolveStats> candidate_stats(targets.size(), SolveStats{.deadline = stats->deadline});
      std::vector<int> candidate_rounds(targets.size(), 0);
      ParallelFor(static_cast<int>(targets.size()), options.num_threads, [&](int c) {
        Policy& candidate = candidates[c];
        for (int d : scope.decision_nodes) {
          const BeliefNode& below = tree.node(d);
          for (int i = 0; i < n; ++i) {
            if (!Contains(below.alive, i) || Contains(below.finishing, i)) continue;
            DestinationSet none = ~DestinationSet{0};  // heading only: finish orders stay as they are
            candidate.waypoint(below.decision_index, i) =
                HeadFor(scenario, tree, below, i, PositionAt(scenario, tree, candidate, d, i),
                        targets[c][i], &none)
                    .waypoint;
          }
        }
        // Heading straight may leave a finish order below out of reach; such a start is
        // made drivable first (Alternate keeps its start when nothing beats it).
        if (!Repair(scenario, tree, scope, &candidate)) return;
        bool converged = false;
        values[c] = rest + Alternate(scenario, quick, &targets[c], tree, &candidate,
                                     &candidate_stats[c], &candidate_rounds[c], &converged, scope);
      });
      int best = -1;
      for (std::size_t c = 0; c < targets.size(); ++c) {
        stats->solves += candidate_stats[c].solves;
        stats->iterations += candidate_stats[c].iterations;
        *rounds += candidate_rounds[c];
        // Smaller gains are the continuous solves' tolerance, not a better choice, and would
        // only buy another pass.
        if (values[c] > value + kMinSubtreeGain * std::max(1.0, std::abs(value)) &&
            (best < 0 || values[c] > values[best])) {
          best = static_cast<int>(c);
        }
      }
      if (best >= 0) {
        value = values[best];
        pt->policy = std::move(candidates[best]);
        improved = true;
      }
    }
    if (!improved) break;
    bool converged = false;
    value = Alternate(scenario, options, nullptr, tree, &pt->policy, stats, rounds, &converged,
                      ScopeOf(tree, 0));
  }
  return value;
}

// A two-robot start that follows a coarser plan's both-alive paths, each robot moving along
// its coarse polyline at constant speed between the coarse checkpoints (so within reach).
PolicyTree FollowChain(const Scenario& scenario, const Planner::Options& options,
                       const Scenario& coarse_scenario, const PolicyTree& coarse) {
  // The coarse both-alive chain: the decision node reached with nobody dead at each checkpoint.
  std::vector<double> times = {0.0};
  std::vector<std::vector<Eigen::Vector2d>> path(scenario.num_robots());
  for (int i = 0; i < scenario.num_robots(); ++i) path[i].push_back(scenario.robots[i].start);
  for (int id : coarse.tree.decision_nodes()) {
    const BeliefNode& node = coarse.tree.node(id);
    if (node.dead != 0 || node.finished != 0) continue;
    times.push_back(coarse_scenario.CheckpointTime(node.checkpoint + 1));
    for (int i = 0; i < scenario.num_robots(); ++i) {
      path[i].push_back(coarse.policy.waypoint(node.decision_index, i));
    }
  }
  auto at = [&](int i, double t) -> Eigen::Vector2d {
    for (std::size_t j = 1; j < times.size(); ++j) {
      if (t <= times[j]) {
        const double f = (t - times[j - 1]) / (times[j] - times[j - 1]);
        return path[i][j - 1] + f * (path[i][j] - path[i][j - 1]);
      }
    }
    return path[i].back();
  };
  return BuildPolicy(scenario, options.tree,
                     [&](const BeliefTree& tree, const BeliefNode& node,
                         const std::vector<Eigen::Vector2d>& positions, std::vector<Move>& moves) {
                       const double t = scenario.CheckpointTime(node.checkpoint + 1);
                       for (int i = 0; i < tree.num_robots(); ++i) {
                         if (!Contains(node.alive, i)) continue;
                         // Clamped, since rounding may put the target a hair out of reach.
                         const Eigen::Vector2d step = at(i, t) - positions[i];
                         const double radius = ReachRadius(scenario, tree, node.id, i);
                         moves[i].waypoint = step.norm() <= radius
                                                 ? at(i, t)
                                                 : Eigen::Vector2d(positions[i] + step * (radius / step.norm()));
                       }
                     });
}

// Whether any robot could reach any destination by the last checkpoint: only then can finish
// orders before it matter.
bool CanFinishEarly(const Scenario& scenario) {
  const double last = scenario.CheckpointTime(scenario.num_checkpoints());
  for (const Robot& robot : scenario.robots) {
    for (const Destination& destination : scenario.destinations) {
      if ((destination.position - robot.start).norm() / robot.speed <= last) return true;
    }
  }
  return false;
}

// Local search over finish orders: toggles one robot's order at one decision node (finish at a
// reachable open destination, another one, or not at all), re-optimises, keeps improvements.
double SearchFinishOrders(const Scenario& scenario, const Planner::Options& options,
                          PolicyTree* pt, double value, SolveStats* stats, int* rounds) {
  for (int pass = 0; pass < options.max_finish_passes; ++pass) {
    bool improved = false;
    const OrdersByKey current = OrdersOf(pt->tree);
    for (int id : pt->tree.decision_nodes()) {
      if (stats->OutOfTime()) return value;
      const BeliefNode& node = pt->tree.node(id);
      if (node.probability <= 0.0) continue;
      const std::vector<RobotSet> key = KeyOf(pt->tree, id);
      for (int i = 0; i < scenario.num_robots() && !improved; ++i) {
        if (!Contains(node.alive, i)) continue;
        const Eigen::Vector2d x = PositionAt(scenario, pt->tree, pt->policy, id, i);
        const double radius = ReachRadius(scenario, pt->tree, id, i);
        const int now = pt->tree.FinishDestination(id, i);
        for (int d = -1; d < scenario.num_destinations() && !improved; ++d) {
          if (d == now) continue;
          if (d >= 0 && (Contains(node.closed, d) ||
                         (scenario.destinations[d].position - x).norm() > radius)) {
            continue;
          }
          OrdersByKey trial = current;
          auto& list = trial[key];
          std::erase_if(list, [&](const FinishOrder& o) { return o.robot == i || o.destination == d; });
          if (d >= 0) list.push_back({i, d});
          if (list.empty()) trial.erase(key);
          PolicyTree candidate = Rebuild(scenario, options, *pt, trial);
          bool converged = false;
          const double v = Alternate(scenario, options, nullptr, candidate.tree, &candidate.policy,
                                     stats, rounds, &converged, ScopeOf(candidate.tree, 0));
          if (v > value + 1e-12 * std::max(1.0, std::abs(value))) {
            value = v;
            *pt = std::move(candidate);
            improved = true;
          }
        }
      }
      if (improved) break;  // the tree changed: scan it again
    }
    if (!improved) break;
  }
  return value;
}
}  // namespace
}  // namespace internal

std::string_view ToString(TerminationType type) {
  switch (type) {
    case TerminationType::kConverged: return "converged";
    case TerminationType::kNoConvergence: return "no_convergence";
    case TerminationType::kNothingToOptimise: return "nothing_to_optimise";
    case TerminationType::kTimeLimit: return "time_limit";
  }
  return "unknown";
}

TerminationType ParseTerminationType(std::string_view text) {
  for (TerminationType type : {TerminationType::kConverged, TerminationType::kNoConvergence,
                               TerminationType::kNothingToOptimise, TerminationType::kTimeLimit}) {
    if (ToString(type) == text) return type;
  }
  throw std::invalid_argument(fmt::format("unknown termination type '{}'", text));
}

bool Planner::Options::IsValid(std::string* why) const {
  auto fail = [&](std::string message) {
    if (why) *why = std::move(message);
    return false;
  };
  if (tree.max_nodes < 1) return fail(fmt::format("tree.max_nodes = {}: must be >= 1", tree.max_nodes));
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
  if (max_finish_passes < 0) {
    return fail(fmt::format("max_finish_passes = {}: must be >= 0", max_finish_passes));
  }
  if (!(max_solve_seconds > 0.0)) {
    return fail(fmt::format("max_solve_seconds = {}: must be > 0", max_solve_seconds));
  }
  if (num_threads < 1) return fail(fmt::format("num_threads = {}: must be >= 1", num_threads));
  if (max_subtree_passes < 0) {
    return fail(fmt::format("max_subtree_passes = {}: must be >= 0", max_subtree_passes));
  }
  if (max_subtree_starts < 1) {
    return fail(fmt::format("max_subtree_starts = {}: must be >= 1", max_subtree_starts));
  }
  if (max_subtree_search_nodes < 0) {
    return fail(fmt::format("max_subtree_search_nodes = {}: must be >= 0", max_subtree_search_nodes));
  }
  if (coarse_to_fine_checkpoints < 1) {
    return fail(fmt::format("coarse_to_fine_checkpoints = {}: must be >= 1", coarse_to_fine_checkpoints));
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

Planner::Planner(Options options) : options_(std::move(options)) {
  std::string why;
  if (!options_.IsValid(&why)) throw std::invalid_argument("Planner::Options: " + why);
}

namespace internal {
namespace {

Clock::time_point DeadlineOf(const Planner::Options& options, Clock::time_point start) {
  return start + std::chrono::duration_cast<Clock::duration>(
                     std::chrono::duration<double>(options.max_solve_seconds));
}

// Every discrete choice of a plan (who goes where at each outcome): two plans that agree on
// them took the same branch of the search.
std::vector<int> ChoicesOf(const Scenario& scenario, const BeliefTree& tree, const Policy& policy) {
  Choices chosen;
  EvaluateRequest request;
  request.chosen = &chosen;
  EvaluatePolicy(scenario, tree, policy, request);
  return chosen.destination;
}

}  // namespace

// Two robots with more checkpoints than this start from coarser plans only (see SolvePlan),
// from at most kMaxChains of them (the best distinct ones): each costs an alternation over
// the whole finer tree.
constexpr int kStraightStartsUpTo = 64;
constexpr int kMaxChains = 4;

// Solve's body. `chains`, when given, receives the best plan of every distinct set of
// discrete choices the starts reached, best first: a finer level starts from each of them.
Planner::Plan SolvePlan(const Planner::Options& options_, const Scenario& scenario,
                        Clock::time_point start_time, Clock::time_point deadline,
                        std::vector<PolicyTree>* chains) {
  using Options = Planner::Options;
  using Plan = Planner::Plan;
  using Summary = Planner::Summary;
  const int n = scenario.num_robots();
  Plan plan;
  plan.scenario = scenario;
  Summary& summary = plan.summary;
  std::vector<Eigen::Vector2d> starts_at;
  for (const Robot& robot : scenario.robots) starts_at.push_back(robot.start);
  const auto starts = internal::CandidateAssignments(
      scenario, n == 32 ? ~RobotSet{0} : (RobotSet{1} << n) - 1, starts_at,
      n == 0 ? 0 : ~DestinationSet{0} >> (64 - scenario.num_destinations()), options_.max_starts);
  // Every start heads straight for its assignment (finishing on arrival); robots a start leaves
  // unassigned (more robots than destinations) wait where they are.
  const int k = scenario.num_checkpoints();
  const bool coarse_start = n == 2 && k > options_.coarse_to_fine_checkpoints &&
                            !internal::CanFinishEarly(scenario);
  std::vector<PolicyTree> initial;
  // The assignment each start holds in its first round (none for the others).
  std::vector<const std::vector<int>*> held;
  // With a coarse start the coarse levels have tried these too (and handed up the best plan
  // of each set of choices they reached), but a plan that only wins with this level's news
  // can be out of their reach: up to kStraightStartsUpTo checkpoints, where they cost
  // milliseconds, the straight starts run here as well.
  const bool straight_starts = !coarse_start || k <= kStraightStartsUpTo;
  for (std::size_t s = 0; s < (straight_starts ? starts.size() : 0); ++s) {
    initial.push_back(StraightPolicy(scenario, starts[s], options_.tree));
    held.push_back(&starts[s]);
  }
  // The usual replan-on-news policy is a start too, so that the plan is never worse than it.
  // Its leaves follow MODEL.md's rules here, which can only raise its value.
  if (straight_starts) {
    PolicyTree reactive = ReactivePolicy(scenario, options_.tree);
    reactive.policy.routes.clear();
    initial.push_back(std::move(reactive));
    held.push_back(nullptr);
  }
  // Many checkpoints: two robots' choices cannot be enumerated any more, so the plans for
  // every other checkpoint (recursively) give the starts, their paths followed at the same
  // pace: the coarse level's best few plans with distinct discrete choices, so that choices
  // that only win with more news are still tried. The start from the coarse
  // optimum is already as good as it (news arrives more often, and a lone survivor is never
  // worse off driving straight from where it is), so adding checkpoints between existing ones
  // never lowers the expected reward.
  if (coarse_start) {
    Scenario coarse = scenario;
    coarse.checkpoints.clear();
    for (int j = k % 2 == 0 ? 2 : 1; j <= k; j += 2) coarse.checkpoints.push_back(scenario.CheckpointTime(j));
    std::vector<PolicyTree> coarse_chains;
    SolvePlan(options_, coarse, Clock::now(), deadline, &coarse_chains);
    for (const PolicyTree& chain : coarse_chains) {
      initial.push_back(FollowChain(scenario, options_, coarse, chain));
      held.push_back(nullptr);
    }
  }
  summary.tree_seconds = internal::SecondsSince(start_time);

  const auto solve_start = Clock::now();
  if (initial.front().tree.num_decision_nodes() == 0) {
    plan.tree = std::move(initial.front().tree);
    plan.policy = std::move(initial.front().policy);
    summary.termination = TerminationType::kNothingToOptimise;
    summary.message = "no decision node: every route is fixed at time 0";
  } else {
    const bool finishes = internal::CanFinishEarly(scenario);
    // From a coarse plan only the nearby choices are in question: alternation finds them
    // without enumerating every combination.
    Options refine = options_;
    refine.max_enumerated_choices = 1;
    // Starts are independent: each thread takes every num_threads-th one and writes only its
    // own slots, so the result does not depend on the number of threads.
    struct StartResult {
      double value = -INFINITY;
      bool converged = false;
      int rounds = 0;
      internal::SolveStats stats;
    };
    std::vector<StartResult> results(initial.size());
    for (StartResult& r : results) r.stats.deadline = deadline;
    internal::ParallelFor(static_cast<int>(initial.size()), options_.num_threads, [&](int s) {
      StartResult& r = results[s];
      PolicyTree& pt = initial[s];
      r.value = internal::Alternate(scenario, coarse_start ? refine : options_, held[s], pt.tree,
                                    &pt.policy, &r.stats, &r.rounds, &r.converged,
                                    internal::ScopeOf(pt.tree, 0));
      if (finishes) {
        r.value = internal::SearchFinishOrders(scenario, options_, &pt, r.value, &r.stats, &r.rounds);
      }
    });
    internal::SolveStats stats;
    stats.deadline = deadline;
    double best = -INFINITY;
    int best_start = 0;
    bool all_converged = true;
    for (std::size_t s = 0; s < initial.size(); ++s) {
      stats.solves += results[s].stats.solves;
      stats.iterations += results[s].stats.iterations;
      summary.num_alternations += results[s].rounds;
      all_converged = all_converged && results[s].converged;
      if (results[s].value > best) {
        best = results[s].value;
        best_start = static_cast<int>(s);
      }
    }
    summary.num_starts = static_cast<int>(initial.size());
    if (chains) {
      std::vector<int> order(initial.size());
      std::iota(order.begin(), order.end(), 0);
      std::stable_sort(order.begin(), order.end(),
                       [&](int a, int b) { return results[a].value > results[b].value; });
      std::vector<std::vector<int>> seen;
      for (int s : order) {
        if (static_cast<int>(chains->size()) == kMaxChains) break;
        std::vector<int> key = ChoicesOf(scenario, initial[s].tree, initial[s].policy);
        if (std::find(seen.begin(), seen.end(), key) != seen.end()) continue;
        seen.push_back(std::move(key));
        chains->push_back(initial[s]);
      }
    }
    // The subtree search is the expensive part: run it once, on the best plan, and only on
    // trees of moderate size.
    PolicyTree best_plan = std::move(initial[best_start]);
    // Two robots have a chain of decision nodes whose choices the enumeration (or the coarse
    // plan) already covers; a restart of a chain's tail would only repeat it.
    if (n > 2 && best_plan.tree.num_decision_nodes() <= options_.max_subtree_search_nodes) {
      internal::SearchSubtrees(scenario, options_, &best_plan, best, &stats,
                               &summary.num_alternations);
    }
    plan.tree = std::move(best_plan.tree);
    plan.policy = std::move(best_plan.policy);
    summary.num_continuous_solves = stats.solves;
    summary.iterations = stats.iterations;
    summary.termination =
        all_converged ? TerminationType::kConverged : TerminationType::kNoConvergence;
    if (stats.OutOfTime()) summary.termination = TerminationType::kTimeLimit;
    summary.message =
        summary.termination == TerminationType::kTimeLimit
            ? fmt::format("stopped by max_solve_seconds = {}: the plan is the best found so far "
                          "(drivable, its expected reward exact)",
                          options_.max_solve_seconds)
        : all_converged
                          ? fmt::format("every one of {} starts reached a fixed point of its "
                                        "discrete choices",
                                        initial.size())
                          : fmt::format("some start hit max_alternations = {}; best plan kept",
                                        options_.max_alternations);
  }
  // Every step above keeps the plan drivable; a plan that is not would be a planner bug, and
  // its expected reward would not mean anything.
  // The slack is Repair's rounding allowance (ReachTolerance) with room to spare, which far
  // from the origin exceeds CheckReachable's default.
  double extent = 0.0;
  for (const Robot& robot : scenario.robots) extent = std::max(extent, robot.start.cwiseAbs().maxCoeff());
  for (const Destination& d : scenario.destinations) extent = std::max(extent, d.position.cwiseAbs().maxCoeff());
  if (const auto problems = CheckReachable(scenario, plan.tree, plan.policy, 1e-9 + 1e-13 * extent);
      !problems.empty()) {
    throw std::logic_error("Planner: internal error, the plan cannot be driven: " + problems.front());
  }
  summary.num_decision_nodes = plan.tree.num_decision_nodes();
  for (int id : plan.tree.decision_nodes()) summary.num_waypoints += Count(plan.tree.node(id).alive);
  summary.solve_seconds = internal::SecondsSince(solve_start);
  plan.evaluation = Evaluate(scenario, plan.tree, plan.policy);
  summary.expected_reward = plan.evaluation.expected_reward;
  summary.total_seconds = internal::SecondsSince(start_time);
  return plan;
}

}  // namespace internal

Planner::Plan Planner::Solve(const Scenario& scenario) const {
  if (auto problems = scenario.Validate(); !problems.empty()) throw ScenarioError(problems);
  const auto start_time = internal::Clock::now();
  return internal::SolvePlan(options_, scenario, start_time, internal::DeadlineOf(options_, start_time),
                             nullptr);
}

}  // namespace hedge

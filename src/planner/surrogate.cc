#include "planner/surrogate.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <unordered_map>
#include <utility>

#include <ceres/ceres.h>

#include "model/leaf_rules.h"
#include "planner/interior.h"

namespace hedge::internal {
namespace {

// Ends an L-BFGS run as soon as the stop condition fires, keeping the iterate it reached (a
// point of the discs, so the waypoints stay drivable).
class StopCallback final : public ceres::IterationCallback {
 public:
  explicit StopCallback(const StopCondition& stop) : stop_(stop) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary&) override {
    return stop_.ShouldStop() ? ceres::SOLVER_TERMINATE_SUCCESSFULLY : ceres::SOLVER_CONTINUE;
  }

 private:
  const StopCondition& stop_;
};

// Calls visit(node, robot, destination, report, fresh) for every survivor of every outcome in
// the scope that `choices` sends somewhere, with its chance of reporting from where `policy`
// has it: the lone survivors' report checkpoints the surrogate freezes. `fresh` marks the
// first visit of a (parent, robot, destination), where the chance is worked out.
// Only the survivors in `robots` are visited: a solve of one robot's waypoints needs only its
// own terms.
template <typename Visit>
void ForEachOutcomeReport(const Scenario& scenario, const BeliefTree& tree, const Policy& policy,
                          const Choices& choices, const Scope& scope, RobotSet robots,
                          Visit&& visit) {
  const int n = scenario.num_robots();
  const int m = scenario.num_destinations();
  const auto& outcomes = tree.outcome_nodes();
  // The outcomes of one parent come together and see each robot at the same waypoint, so a
  // robot's chance of reporting from there is worked out once per parent and destination
  // (with one checkpoint, once per destination instead of once for each of 2^(n-1) outcomes).
  std::vector<int> parent_of(n, -2);
  std::vector<double> report(static_cast<std::size_t>(n) * m, -1.0);  // -1: not yet known
  for (const int o : scope.outcomes) {
    const BeliefNode& node = tree.node(outcomes[o]);
    const RobotSet visited = node.alive & robots;
    if (visited == 0) continue;
    for (int i = 0; i < n; ++i) {
      const int d = choices.destination[o * n + i];
      if (!Contains(visited, i) || d < 0) continue;
      double* const known = &report[static_cast<std::size_t>(i) * m];
      if (parent_of[i] != node.parent) {
        parent_of[i] = node.parent;
        std::fill_n(known, m, -1.0);
      }
      const bool fresh = known[d] < 0.0;
      if (fresh) {
        const Eigen::Vector2d x = PositionAt(scenario, tree, policy, node.id, i);
        known[d] = DriveTo(scenario, i, node.checkpoint, x, d).report_probability;
      }
      visit(node, i, d, known[d], fresh);
    }
  }
}

}  // namespace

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
      for (int c = node.first_child; c < node.first_child + node.num_children; ++c)
        queue.push_back(c);
    } else if (const auto it = std::lower_bound(outcomes.begin(), outcomes.end(), node.id);
               it != outcomes.end() && *it == node.id) {
      scope.outcomes.push_back(static_cast<int>(it - outcomes.begin()));
    }
  }
  return scope;
}

double ScopeValue(const Scenario& scenario, const BeliefTree& tree, const Policy& policy,
                  const Scope& scope) {
  EvaluateRequest inside;
  inside.only_decision_nodes = &scope.decision_nodes;
  inside.only_outcomes = &scope.outcomes;
  return EvaluatePolicy(scenario, tree, policy, inside);
}

FreeWaypoints FreeWaypointsOf(const Scenario& scenario, const BeliefTree& tree,
                              const Policy& policy, const std::vector<int>& robots,
                              const Scope& scope) {
  const int n = scenario.num_robots();
  FreeWaypoints free;
  // Keyed by waypoint index: a scope is often a small part of a large tree, and a whole-tree
  // table per call cost more than the solve.
  std::unordered_map<int, int> slot;
  auto slot_of = [&](int w) {
    const auto it = slot.find(w);
    return it == slot.end() ? -1 : it->second;
  };
  for (int id : scope.decision_nodes) {
    const BeliefNode& node = tree.node(id);
    for (int i : robots) {
      // A finisher's entry is its destination: nothing to optimise.
      if (!Contains(node.alive, i) || Contains(node.finishing, i)) continue;
      const int w = node.decision_index * n + i;
      slot[w] = static_cast<int>(free.index.size());
      free.index.push_back(w);
      free.radius.push_back(ReachRadius(scenario, tree, id, i));
      const int parent =
          node.parent < 0 ? -1 : slot_of(tree.node(node.parent).decision_index * n + i);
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
      const int v = slot_of(tree.node(node.parent).decision_index * n + i);
      if (v < 0) continue;
      free.finish_reach.push_back({v, scenario.destinations[tree.FinishDestination(id, i)].position,
                                   ReachRadius(scenario, tree, id, i)});
    }
  }
  return free;
}

// The terms of the free waypoints, with each lone survivor's report checkpoint frozen at the
// one its current position gives: the surrogate is then a weighted sum of distances, concave,
// and exact wherever the report checkpoint does not change (the alternation re-derives it).
std::vector<Term> TermsOf(const Scenario& scenario, const BeliefTree& tree, const Policy& policy,
                          const Choices& choices, const FreeWaypoints& free, const Scope& scope) {
  const int n = scenario.num_robots();
  // (waypoint index, position in `free`), sorted: looked up by bisection, not through a
  // whole-tree table (see FreeWaypointsOf).
  std::vector<std::pair<int, int>> slots(free.index.size());
  for (std::size_t v = 0; v < free.index.size(); ++v)
    slots[v] = {free.index[v], static_cast<int>(v)};
  std::sort(slots.begin(), slots.end());
  auto slot_of = [&](int w) {
    const auto it = std::lower_bound(slots.begin(), slots.end(), std::pair<int, int>{w, -1});
    return it != slots.end() && it->first == w ? it->second : -1;
  };
  std::vector<Term> terms;
  // Terms of one waypoint toward one destination are one term: their weights and constants
  // add. With one checkpoint a waypoint has a term in each of 2^(n-1) outcomes but at most m
  // distinct ones, so each L-BFGS step costs (waypoints x destinations), not outcomes.
  const int m = scenario.num_destinations();
  std::vector<int> merged(free.index.size() * static_cast<std::size_t>(m), -1);
  // Each robot's slot at the parent last seen: the outcomes of a parent come together.
  std::vector<std::pair<int, int>> last_slot(n, {-2, -1});
  auto add = [&](const BeliefNode& node, int i, int d, double report, bool = false) {
    if (node.parent < 0 || d < 0) return;
    auto& [parent, v] = last_slot[i];
    if (parent != node.parent) {
      parent = node.parent;
      v = slot_of(tree.node(node.parent).decision_index * n + i);
    }
    if (v < 0) return;
    const double weight = node.probability * report * scenario.time_cost / scenario.robots[i].speed;
    const double constant = node.probability * report *
                            (scenario.destinations[d].reward - scenario.time_cost * node.time);
    if (!(weight > 0.0)) return;
    int& at = merged[static_cast<std::size_t>(v) * m + d];
    if (at >= 0) {
      terms[at].weight += weight;
      terms[at].constant += constant;
      return;
    }
    at = static_cast<int>(terms.size());
    terms.push_back({v, scenario.destinations[d].position, weight, constant});
  };
  RobotSet robots = 0;
  for (const int w : free.index) robots |= RobotSet{1} << (w % n);
  ForEachOutcomeReport(scenario, tree, policy, choices, scope, robots, add);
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
void ReportsOf(const Scenario& scenario, const BeliefTree& tree, const Policy& policy,
               const Choices& choices, const Scope& scope, std::vector<double>* reports) {
  reports->clear();
  // Only the chances worked out (once per parent, robot and destination): under the same
  // choices every outcome's is one of them, in the same order.
  ForEachOutcomeReport(scenario, tree, policy, choices, scope, ~RobotSet{0},
                       [&](const BeliefNode&, int, int, double report, bool fresh) {
                         if (fresh) reports->push_back(report);
                       });
}

// Maximises the expected reward over `free` with `choices` held fixed, starting from `policy`
// (which it updates). Concave in the waypoints, so the local optimum L-BFGS finds is global.
// Returns the value of the free waypoints' terms (TermsOf), not of the whole tree.
double SolveFixedChoices(const Scenario& scenario, const BeliefTree& tree,
                         const Planner::Options& options, const Choices& choices,
                         const FreeWaypoints& free, const Scope& scope, Policy* policy,
                         SolveStats* stats) {
  return SolveTerms(options, free, TermsOf(scenario, tree, *policy, choices, free, scope), policy,
                    stats);
}

double TermsValue(const std::vector<Term>& terms, const std::vector<Eigen::Vector2d>& x) {
  double value = 0.0;
  for (const Term& term : terms) {
    value += term.constant - term.weight * (x[term.var] - term.destination).norm();
  }
  return value;
}

namespace {

// The interior-point solve's limits (Options::interior_point): it converges in 15-50
// iterations, or stalls near a gap of 1e-12 in double precision on trees of a thousand
// waypoints; a gap of 1e-9 of the terms' size is closer to the optimum than L-BFGS gets where
// it creeps, so L-BFGS is run only where the gap stays above that.
constexpr int kInteriorIterations = 100;
constexpr double kInteriorTolerance = 1e-12;
constexpr double kInteriorEnough = 1e-9;

}  // namespace

double SolveTerms(const Planner::Options& options, const FreeWaypoints& free,
                  std::vector<Term> terms, Policy* policy, SolveStats* stats) {
  InteriorResult interior;
  if (options.interior_point.value_or(false)) {
    std::vector<Eigen::Vector2d> start(free.index.size());
    for (std::size_t v = 0; v < start.size(); ++v) start[v] = policy->waypoints[free.index[v]];
    interior =
        SolveTermsInterior(free, terms, start, kInteriorIterations,
                           std::max(options.function_tolerance, kInteriorTolerance), stats->stop);
    stats->iterations += interior.iterations;
    if (interior.ok && interior.relative_gap <= kInteriorEnough) {
      for (std::size_t v = 0; v < start.size(); ++v)
        policy->waypoints[free.index[v]] = interior.x[v];
      ++stats->solves;
      return TermsValue(terms, interior.x);
    }
  }
  // L-BFGS keeps the interior-point solve's point where that is better (it stopped early).
  const double interior_value = interior.ok ? TermsValue(terms, interior.x) : -INFINITY;
  auto* objective = new FixedChoiceObjective(free, std::move(terms));
  ceres::GradientProblem problem(objective);  // takes ownership
  std::vector<double> parameters(2 * free.index.size());
  for (std::size_t v = 0; v < free.index.size(); ++v) {
    const Eigen::Vector2d base =
        free.parent[v] < 0 ? free.origin[v] : policy->waypoints[free.index[free.parent[v]]];
    const Eigen::Vector2d offset = (policy->waypoints[free.index[v]] - base) / free.radius[v];
    // Start just inside the circle: on it, the radial derivative vanishes and L-BFGS could not
    // leave the circle when the optimum is inside.
    const Eigen::Vector2d u =
        DiscParameter(offset * std::min(1.0, 0.98 / std::max(offset.norm(), 1e-300)));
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
  // Each L-BFGS step starts from the inverse Hessian scaled by s'y / y'y (Nocedal and Wright,
  // eq. 7.20) rather than the identity: the diagonal preconditioning above evens the
  // curvatures out enough for one scalar, and the solves converge instead of creeping (two
  // robots at k = 12: 9,037 iterations and 64 of 154 solves at the cap -> 1,959 and none;
  // 6 robots x 4 checkpoints: 1.43 million iterations -> 0.73 million).
  solver_options.use_approximate_eigenvalue_bfgs_scaling = true;
  StopCallback stop(stats->stop);
  solver_options.callbacks.push_back(&stop);
  ceres::GradientProblemSolver::Summary summary;
  ceres::Solve(solver_options, problem, parameters.data(), &summary);
  std::vector<Eigen::Vector2d> x(free.index.size());
  objective->Positions(parameters.data(), &x);
  ++stats->solves;
  stats->iterations += static_cast<int>(summary.iterations.size());
  bool converged = summary.termination_type == ceres::CONVERGENCE;
  double value = objective->Value(x);
  if (interior_value > value) {
    x = std::move(interior.x);
    value = interior_value;
    converged = interior.converged;
  }
  if (!converged) ++stats->unconverged;
  for (std::size_t v = 0; v < free.index.size(); ++v) policy->waypoints[free.index[v]] = x[v];
  return value;
}

}  // namespace hedge::internal

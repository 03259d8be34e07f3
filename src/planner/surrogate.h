// The surrogate objective of one continuous solve: with every discrete choice fixed (who goes
// where at each outcome, each lone survivor's report checkpoint frozen) the expected reward is a
// positively weighted sum of -|d - x| terms, concave in the waypoints (docs/model.md), which
// L-BFGS maximises over the reach discs through the disc map.
#pragma once

#include <chrono>
#include <vector>

#include <Eigen/Core>
#include <ceres/first_order_function.h>

#include "model/evaluate_internal.h"
#include "hedge/belief_tree.h"
#include "hedge/planner.h"
#include "hedge/policy.h"
#include "hedge/scenario.h"
#include "hedge/stop_condition.h"
#include "model/disc_map.h"

namespace hedge::internal {

using Clock = std::chrono::steady_clock;

// The waypoints one continuous solve moves: (decision node, robot) pairs, parents first.
struct FreeWaypoints {
  std::vector<int> index;      // into Policy::waypoints
  std::vector<int> parent;     // position in this list of the same robot's previous waypoint, or -1
  std::vector<double> radius;  // reach radius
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

// The scope of the subtree rooted at decision node `root` (the whole tree for 0).
Scope ScopeOf(const BeliefTree& tree, int root);

// The scope's share of the policy's expected reward (its decision nodes' finishes and its
// outcomes), at a cost in proportion to its size: a search that re-plans a subtree counts the
// rest of the plan as the whole value less this.
double ScopeValue(const Scenario& scenario, const BeliefTree& tree, const Policy& policy,
                  const Scope& scope);

// The waypoints of `robots` in the scope, with where they start from under `policy`.
FreeWaypoints FreeWaypointsOf(const Scenario& scenario, const BeliefTree& tree,
                              const Policy& policy, const std::vector<int>& robots,
                              const Scope& scope);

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
                          const Choices& choices, const FreeWaypoints& free, const Scope& scope);

// The survivors' chances of reporting under `choices`, as TermsOf freezes them, once for each
// parent, robot and destination the outcomes use (every outcome's is one of these): with the
// choices, these fix every term of the surrogate, so when neither changes over an alternation
// round the next round would solve the same problems again. Two lists are comparable only under
// the same choices. Into `reports`, whose storage is reused.
void ReportsOf(const Scenario& scenario, const BeliefTree& tree, const Policy& policy,
               const Choices& choices, const Scope& scope, std::vector<double>* reports);

// The expected reward of `terms` at positions x of their waypoints: sum of constant - weight
// |x - destination|.
double TermsValue(const std::vector<Term>& terms, const std::vector<Eigen::Vector2d>& x);

// The weighted distance sum of TermsOf (to minimise) as a function of the free waypoints'
// disc parameters, with the finish-reach penalty.
class FixedChoiceObjective final : public ceres::FirstOrderFunction {
 public:
  FixedChoiceObjective(const FreeWaypoints& free, std::vector<Term> terms)
      : free_(free),
        terms_(std::move(terms)),
        x_(free.index.size()),
        dx_(free.index.size()),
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
  double Value(const std::vector<Eigen::Vector2d>& x) const { return TermsValue(terms_, x); }

  bool Evaluate(const double* parameters, double* cost, double* gradient) const override {
    Positions(parameters, &x_, gradient ? &maps_ : nullptr);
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
        const Eigen::Vector2d u =
            Eigen::Vector2d(parameters[2 * v], parameters[2 * v + 1]) / scale_[v];
        const Eigen::Vector2d g =
            (free_.radius[v] / scale_[v]) * DiscJacobianTimes(maps_[v], u, dx_[v]);
        gradient[2 * v] = g.x();
        gradient[2 * v + 1] = g.y();
      }
    }
    return true;
  }

  void Positions(const double* parameters, std::vector<Eigen::Vector2d>* x) const {
    Positions(parameters, x, nullptr);
  }

 private:
  // With `maps`, each waypoint's disc map is kept for the gradient.
  void Positions(const double* parameters, std::vector<Eigen::Vector2d>* x,
                 std::vector<DiscMapAt>* maps) const {
    if (maps) maps->resize(free_.index.size());
    for (std::size_t v = 0; v < free_.index.size(); ++v) {
      const Eigen::Vector2d base = free_.parent[v] < 0 ? free_.origin[v] : (*x)[free_.parent[v]];
      const Eigen::Vector2d u =
          Eigen::Vector2d(parameters[2 * v], parameters[2 * v + 1]) / scale_[v];
      Eigen::Vector2d offset;
      if (maps) {
        (*maps)[v] = DiscMapOf(u);
        offset = (*maps)[v].point;
      } else {
        offset = DiscPoint(u);
      }
      (*x)[v] = base + free_.radius[v] * offset;
    }
  }

  const FreeWaypoints& free_;
  const std::vector<Term> terms_;
  mutable std::vector<Eigen::Vector2d> x_;
  mutable std::vector<Eigen::Vector2d> dx_;
  mutable std::vector<DiscMapAt> maps_;
  std::vector<double> scale_;
};

struct SolveStats {
  int solves = 0;
  int iterations = 0;
  // Solves that stopped before converging (max_lbfgs_iterations, or a failed line search).
  int unconverged = 0;
  // When the search must stop (Options::max_seconds and the caller's condition): every
  // loop checks it, and so does every L-BFGS iteration.
  StopCondition stop;
  bool OutOfTime() const { return stop.ShouldStop(); }
};

// Maximises the expected reward over `free` with `choices` held fixed, starting from `policy`
// (which it updates). Concave in the waypoints, so the local optimum L-BFGS finds is global.
// Returns the value of the free waypoints' terms (TermsOf), not of the whole tree.
double SolveFixedChoices(const Scenario& scenario, const BeliefTree& tree,
                         const Planner::Options& options, const Choices& choices,
                         const FreeWaypoints& free, const Scope& scope, Policy* policy,
                         SolveStats* stats);

// The same with the terms given (TermsOf's, for `free` at `policy`): a search that changes only
// a few outcomes' choices builds the rest of the terms once.
double SolveTerms(const Planner::Options& options, const FreeWaypoints& free,
                  std::vector<Term> terms, Policy* policy, SolveStats* stats);

}  // namespace hedge::internal

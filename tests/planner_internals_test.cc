// Unit tests of the planner's internals (hedge::internal): the disc map, the surrogate
// objective's gradient, Repair. The planner tests check them only end to end; here each is
// checked against an independent reason (finite differences, the map's definition, geometry).
#include <algorithm>
#include <atomic>
#include <stdexcept>
#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "model/evaluate_internal.h"
#include "hedge/baselines.h"
#include "hedge/planner.h"
#include "hedge/policy.h"
#include "planner/alternation.h"
#include "planner/interior.h"
#include "planner/parallel.h"
#include "model/disc_map.h"
#include "model/policy_rules.h"
#include "planner/surrogate.h"

#include "test_support.h"

#include <doctest/doctest.h>

namespace {

// Parameters in a ring around pi/2 (where the map reaches the circle), near 0 (the series
// branch) and far out (the map folds back inside).
std::vector<Eigen::Vector2d> SampleParameters(std::mt19937& rng) {
  std::uniform_real_distribution<double> angle(-M_PI, M_PI);
  std::vector<Eigen::Vector2d> us = {Eigen::Vector2d::Zero(), {1e-6, -2e-6}, {5e-5, 3e-5}};
  for (double r : {1e-3, 0.1, 0.7, 1.2, M_PI / 2 - 1e-3, M_PI / 2, 2.0, 3.0, 4.5, 10.0}) {
    const double a = angle(rng);
    us.push_back(r * Eigen::Vector2d(std::cos(a), std::sin(a)));
  }
  return us;
}

}  // namespace

TEST_CASE("DiscPoint: maps the plane into the closed unit disc, onto it within |u| <= pi/2") {
  std::mt19937 rng(1);
  for (const Eigen::Vector2d& u : SampleParameters(rng)) {
    CAPTURE(u.transpose());
    const Eigen::Vector2d w = hedge::internal::DiscPoint(u);
    CHECK(w.norm() <= 1.0 + 1e-15);
    // By definition w = sin(|u|) u / |u|: the same direction, length |sin|u||.
    if (u.norm() > 0) {
      CHECK(w.norm() == doctest::Approx(std::abs(std::sin(u.norm()))).epsilon(1e-14));
      CHECK(w.dot(u) * std::sin(u.norm()) >= 0.0);
    } else {
      CHECK(w.norm() == 0.0);
    }
  }
  CHECK(hedge::internal::DiscPoint({M_PI / 2, 0.0}).x() == doctest::Approx(1.0).epsilon(1e-15));
}

TEST_CASE("DiscParameter: inverts DiscPoint on the disc (round trip both ways)") {
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> coord(-1.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    Eigen::Vector2d w(coord(rng), coord(rng));
    if (trial % 10 == 0) w.normalize();  // on the circle
    if (trial % 10 == 1) w *= 1e-13;     // at the centre
    if (w.norm() > 1.0) continue;
    CAPTURE(w.transpose());
    const Eigen::Vector2d u = hedge::internal::DiscParameter(w);
    CHECK(u.norm() <= M_PI / 2 + 1e-12);  // the smallest parameter: within the first fold
    CHECK((hedge::internal::DiscPoint(u) - w).norm() <= 1e-14);
  }
  // Within |u| < pi/2 the map is one-to-one, so the parameter comes back too.
  for (double r : {0.0, 1e-8, 0.3, 1.0, 1.5}) {
    const Eigen::Vector2d u = r * Eigen::Vector2d(0.6, -0.8);
    CHECK((hedge::internal::DiscParameter(hedge::internal::DiscPoint(u)) - u).norm() <= 1e-12);
  }
}

TEST_CASE("DiscPointJacobianTimes: matches central finite differences of DiscPoint") {
  std::mt19937 rng(3);
  const double h = 1e-6;
  for (const Eigen::Vector2d& u : SampleParameters(rng)) {
    for (const Eigen::Vector2d& g :
         {Eigen::Vector2d(1.0, 0.0), Eigen::Vector2d(0.0, 1.0), Eigen::Vector2d(0.3, -2.0)}) {
      CAPTURE(u.transpose());
      CAPTURE(g.transpose());
      // (J^T g)_a = g . d DiscPoint / d u_a.
      Eigen::Vector2d expected;
      for (int a = 0; a < 2; ++a) {
        Eigen::Vector2d step = Eigen::Vector2d::Zero();
        step[a] = h;
        expected[a] =
            g.dot(hedge::internal::DiscPoint(u + step) - hedge::internal::DiscPoint(u - step)) /
            (2 * h);
      }
      CHECK((hedge::internal::DiscPointJacobianTimes(u, g) - expected).norm() <=
            1e-8 * (1 + g.norm()));
    }
  }
}

namespace {

// The surrogate of the whole tree with the choices the policy's positions give.
struct Surrogate {
  hedge::internal::Scope scope;
  hedge::internal::FreeWaypoints free;
  std::vector<hedge::internal::Term> terms;
};

Surrogate SurrogateOf(const hedge::Scenario& s, const hedge::BeliefTree& tree,
                      const hedge::Policy& policy) {
  Surrogate out;
  out.scope = hedge::internal::ScopeOf(tree, 0);
  std::vector<int> robots(s.num_robots());
  for (int i = 0; i < s.num_robots(); ++i) robots[i] = i;
  out.free = hedge::internal::FreeWaypointsOf(s, tree, policy, robots, out.scope);
  hedge::internal::Choices choices;
  hedge::internal::EvaluateRequest request;
  request.chosen = &choices;
  hedge::internal::EvaluatePolicy(s, tree, policy, request);
  out.terms = hedge::internal::TermsOf(s, tree, policy, choices, out.free, out.scope);
  return out;
}

}  // namespace

TEST_CASE("FixedChoiceObjective: its gradient matches central finite differences of its cost") {
  // Two, three and four robots, with and without finish orders (early_finish has them, so the
  // finish-reach penalty is in the cost too).
  for (const char* file :
       {"thesis_fig14.yaml", "three_robots.yaml", "four_robots.yaml", "early_finish.yaml"}) {
    CAPTURE(file);
    const hedge::Scenario s = hedge::test::LoadShipped(file);
    const hedge::PolicyTree pt = hedge::ReactivePolicy(s);
    const Surrogate sur = SurrogateOf(s, pt.tree, pt.policy);
    REQUIRE(!sur.free.index.empty());
    REQUIRE(!sur.terms.empty());
    hedge::internal::FixedChoiceObjective objective(sur.free, sur.terms);
    const int p = objective.NumParameters();
    std::mt19937 rng(4);
    std::uniform_real_distribution<double> coord(-1.2, 1.2);
    for (int trial = 0; trial < 5; ++trial) {
      std::vector<double> x(p);
      for (double& v : x) v = coord(rng);
      double cost = 0.0;
      std::vector<double> gradient(p);
      REQUIRE(objective.Evaluate(x.data(), &cost, gradient.data()));
      double scale = 1.0;
      for (double g : gradient) scale = std::max(scale, std::abs(g));
      for (int a = 0; a < p; ++a) {
        const double h = 1e-6;
        std::vector<double> plus = x, minus = x;
        plus[a] += h;
        minus[a] -= h;
        double up = 0.0, down = 0.0;
        REQUIRE(objective.Evaluate(plus.data(), &up, nullptr));
        REQUIRE(objective.Evaluate(minus.data(), &down, nullptr));
        CAPTURE(a);
        CHECK(gradient[a] == doctest::Approx((up - down) / (2 * h)).epsilon(1e-5).scale(scale));
      }
      // Its cost is the weighted distance sum the terms describe (the reward to maximise is
      // the constants minus it), plus a penalty that is zero while every finish is in reach.
      std::vector<Eigen::Vector2d> positions(sur.free.index.size());
      objective.Positions(x.data(), &positions);
      double distances = 0.0, constants = 0.0;
      for (const hedge::internal::Term& term : sur.terms) {
        distances += term.weight * (positions[term.var] - term.destination).norm();
        constants += term.constant;
      }
      CHECK(cost >= distances - 1e-9 * (1 + distances));
      CHECK(objective.Value(positions) == doctest::Approx(constants - distances).epsilon(1e-12));
      bool finishes_in_reach = true;
      for (const auto& reach : sur.free.finish_reach) {
        finishes_in_reach =
            finishes_in_reach && (positions[reach.var] - reach.destination).norm() <= reach.radius;
      }
      if (finishes_in_reach) CHECK(cost == doctest::Approx(distances).epsilon(1e-12));
    }
  }
}

namespace {

using hedge::internal::FreeWaypoints;
using hedge::internal::Term;

double ValueOf(const std::vector<Term>& terms, const std::vector<Eigen::Vector2d>& x) {
  double value = 0.0;
  for (const Term& term : terms)
    value += term.constant - term.weight * (x[term.var] - term.destination).norm();
  return value;
}

// Every waypoint strictly within its reach of its parent (or origin) and every finish reach.
bool StrictlyInside(const FreeWaypoints& free, const std::vector<Eigen::Vector2d>& x) {
  for (std::size_t v = 0; v < x.size(); ++v) {
    const Eigen::Vector2d base = free.parent[v] < 0 ? free.origin[v] : x[free.parent[v]];
    if (!((x[v] - base).norm() < free.radius[v])) return false;
  }
  for (const auto& reach : free.finish_reach) {
    if (!((x[reach.var] - reach.destination).norm() < reach.radius)) return false;
  }
  return true;
}

// The largest value found by small moves of one waypoint: alone (its children's offsets
// change), with its whole subtree (their offsets kept), and turning its subtree about its
// parent, over random directions. A necessary condition of optimality only, which the
// comparisons with L-BFGS and the geometric optima complement.
double BestNearby(const FreeWaypoints& free, const std::vector<Term>& terms,
                  const std::vector<Eigen::Vector2d>& x, std::mt19937& rng) {
  std::uniform_real_distribution<double> angle(-M_PI, M_PI);
  double best = ValueOf(terms, x);
  const int n = static_cast<int>(x.size());
  auto try_point = [&](const std::vector<Eigen::Vector2d>& y) {
    if (StrictlyInside(free, y)) best = std::max(best, ValueOf(terms, y));
  };
  for (int v = 0; v < n; ++v) {
    std::vector<char> below(n, 0);  // v and every waypoint under it (parents come first)
    below[v] = 1;
    for (int w = v + 1; w < n; ++w) below[w] = free.parent[w] >= 0 && below[free.parent[w]];
    const Eigen::Vector2d pivot = free.parent[v] < 0 ? free.origin[v] : x[free.parent[v]];
    for (int k = 0; k < 24; ++k) {
      for (const double step : {1e-3, 1e-5}) {
        const double a = angle(rng);
        const Eigen::Vector2d move =
            step * free.radius[v] * Eigen::Vector2d(std::cos(a), std::sin(a));
        std::vector<Eigen::Vector2d> alone = x, subtree = x, turned = x;
        alone[v] += move;
        const double turn = k % 2 ? step : -step;
        const Eigen::Matrix2d rotation =
            (Eigen::Matrix2d() << std::cos(turn), -std::sin(turn), std::sin(turn), std::cos(turn))
                .finished();
        for (int w = 0; w < n; ++w) {
          if (!below[w]) continue;
          subtree[w] += move;
          turned[w] = pivot + rotation * (x[w] - pivot);
        }
        try_point(alone);
        try_point(subtree);
        try_point(turned);
      }
    }
  }
  return best;
}

FreeWaypoints OneWaypoint(double radius) {
  FreeWaypoints free;
  free.index = {0};
  free.parent = {-1};
  free.radius = {radius};
  free.origin = {Eigen::Vector2d::Zero()};
  return free;
}

}  // namespace

TEST_CASE(
    "SolveTermsInterior: one waypoint goes to its destination, or as near as its reach allows") {
  // A destination within reach is the optimum itself (the kink L-BFGS creeps toward); one out
  // of reach gives the rim point on the straight line to it.
  const FreeWaypoints free = OneWaypoint(1.0);
  const std::vector<Eigen::Vector2d> start = {{0.3, 0.4}};
  for (const Eigen::Vector2d& d :
       {Eigen::Vector2d(0.5, 0.0), Eigen::Vector2d(-0.2, 0.7), Eigen::Vector2d(2.0, 0.0),
        Eigen::Vector2d(3.0, -4.0), Eigen::Vector2d(1.0, 0.0)}) {
    CAPTURE(d.transpose());
    const std::vector<Term> terms = {{0, d, 0.01, 0.0}};
    const auto result = hedge::internal::SolveTermsInterior(free, terms, start, 100, 1e-12);
    REQUIRE(result.ok);
    CHECK(result.converged);
    CHECK(result.iterations <= 40);
    const Eigen::Vector2d expected = d.norm() <= 1.0 ? d : Eigen::Vector2d(d.normalized());
    CHECK((result.x[0] - expected).norm() < 1e-7);
    CHECK(result.x[0].norm() < 1.0);
  }
}

TEST_CASE(
    "SolveTermsInterior: the Fermat point of a triangle, and a vertex that outweighs the rest") {
  // Equal weights to three vertices with every angle below 120 degrees: the optimum is where
  // the three unit vectors to them sum to zero. A vertex whose weight is at least the pull of
  // the others' unit vectors there is the optimum itself.
  const FreeWaypoints free = OneWaypoint(100.0);
  const std::vector<Eigen::Vector2d> vertices = {{0.0, 0.0}, {4.0, 0.0}, {1.0, 3.0}};
  std::vector<Term> terms;
  for (int a = 0; a < 3; ++a) terms.push_back({0, vertices[a], 1.0, 0.0});
  auto result = hedge::internal::SolveTermsInterior(free, terms, {{2.0, 5.0}}, 100, 1e-12);
  REQUIRE(result.ok);
  CHECK(result.converged);
  Eigen::Vector2d pull = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& d : vertices) pull += (d - result.x[0]).normalized();
  CHECK(pull.norm() < 1e-6);

  terms[0].weight = 2.5;  // the unit vectors from (0, 0) to the others sum to 1.9 in length
  result = hedge::internal::SolveTermsInterior(free, terms, {{2.0, 5.0}}, 100, 1e-12);
  REQUIRE(result.ok);
  CHECK(result.converged);
  CHECK(result.x[0].norm() < 1e-8);
}

TEST_CASE(
    "SolveTermsInterior: on shipped surrogates, at least L-BFGS's value and no better point "
    "nearby") {
  for (const char* file : {"thesis_fig14.yaml", "three_robots.yaml", "four_robots.yaml",
                           "early_finish.yaml", "more_destinations_than_robots.yaml"}) {
    CAPTURE(file);
    const hedge::Scenario s = hedge::test::LoadShipped(file);
    const hedge::PolicyTree pt = hedge::ReactivePolicy(s);
    const Surrogate sur = SurrogateOf(s, pt.tree, pt.policy);
    REQUIRE(!sur.terms.empty());
    std::vector<Eigen::Vector2d> start(sur.free.index.size());
    for (std::size_t v = 0; v < start.size(); ++v)
      start[v] = pt.policy.waypoints[sur.free.index[v]];
    const auto result = hedge::internal::SolveTermsInterior(sur.free, sur.terms, start, 100, 1e-12);
    if (!result.ok) {
      // Only a finish reach that leaves no interior may refuse.
      CHECK(!sur.free.finish_reach.empty());
      continue;
    }
    CHECK(result.converged);
    CHECK(StrictlyInside(sur.free, result.x));
    double size = 0.0;
    for (const Term& term : sur.terms)
      size += std::abs(term.constant) + term.weight * sur.free.radius[term.var];
    const double value = ValueOf(sur.terms, result.x);
    // L-BFGS from the same start, with the planner's options.
    hedge::Policy lbfgs = pt.policy;
    hedge::internal::SolveStats stats;
    const double lbfgs_value =
        hedge::internal::SolveTerms(hedge::Planner::Options(), sur.free, sur.terms, &lbfgs, &stats);
    CHECK(value >= lbfgs_value - 1e-9 * size);
    std::mt19937 rng(7);
    CHECK(BestNearby(sur.free, sur.terms, result.x, rng) <= value + 1e-9 * size);
  }
}

TEST_CASE("SolveTermsInterior: the nearby check itself finds a chain that is off its optimum") {
  // A straight chain along x whose first waypoint is pulled toward (0, 5): moving either
  // waypoint alone loses, turning the chain about its origin gains. The solve finds better.
  FreeWaypoints free;
  free.index = {0, 1};
  free.parent = {-1, 0};
  free.radius = {1.0, 1.0};
  free.origin = {Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
  const std::vector<Term> terms = {{1, {5.0, 0.0}, 1.0, 0.0}, {0, {0.0, 5.0}, 0.1, 0.0}};
  const std::vector<Eigen::Vector2d> chain = {{1.0 - 1e-9, 0.0}, {2.0 - 2e-9, 0.0}};
  std::mt19937 rng(3);
  CHECK(BestNearby(free, terms, chain, rng) > ValueOf(terms, chain) + 1e-6);
  const auto result = hedge::internal::SolveTermsInterior(free, terms, chain, 100, 1e-12);
  REQUIRE(result.ok);
  CHECK(result.converged);
  CHECK(ValueOf(terms, result.x) > ValueOf(terms, chain) + 1e-6);
  CHECK(BestNearby(free, terms, result.x, rng) <= ValueOf(terms, result.x) + 1e-9);
}

TEST_CASE("SolveTermsInterior: random trees of waypoints, no better point nearby") {
  // Robots' waypoint trees of up to 12 waypoints, 0-3 terms each, destinations near and far:
  // kinks (a waypoint on its destination), rims and interiors all occur.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int kinks = 0, rims = 0;
  for (int trial = 0; trial < 60; ++trial) {
    CAPTURE(trial);
    FreeWaypoints free;
    const int n = 1 + static_cast<int>(unit(rng) * 12);
    std::vector<Term> terms;
    std::vector<Eigen::Vector2d> start(n);
    for (int v = 0; v < n; ++v) {
      free.index.push_back(v);
      free.parent.push_back(v == 0 ? -1 : static_cast<int>(unit(rng) * v));
      free.radius.push_back(0.5 + 2.0 * unit(rng));
      free.origin.push_back(v == 0 ? Eigen::Vector2d(4 * unit(rng), 4 * unit(rng))
                                   : Eigen::Vector2d::Zero());
      const Eigen::Vector2d base = free.parent[v] < 0 ? free.origin[v] : start[free.parent[v]];
      start[v] = base + 0.9 * free.radius[v] * Eigen::Vector2d(unit(rng) - 0.5, unit(rng) - 0.5);
      const int count = static_cast<int>(unit(rng) * 4);
      for (int k = 0; k < count; ++k) {
        terms.push_back({v, Eigen::Vector2d(-8 + 16 * unit(rng), -8 + 16 * unit(rng)),
                         std::pow(10.0, -3 * unit(rng)), unit(rng)});
      }
    }
    if (terms.empty()) continue;
    const auto result = hedge::internal::SolveTermsInterior(free, terms, start, 100, 1e-12);
    REQUIRE(result.ok);
    CHECK(result.converged);
    REQUIRE(StrictlyInside(free, result.x));
    double size = 0.0;
    for (const Term& term : terms)
      size += std::abs(term.constant) + term.weight * free.radius[term.var];
    const double value = ValueOf(terms, result.x);
    CHECK(BestNearby(free, terms, result.x, rng) <= value + 1e-9 * size);
    for (const Term& term : terms) kinks += (result.x[term.var] - term.destination).norm() < 1e-6;
    for (int v = 0; v < n; ++v) {
      const Eigen::Vector2d base = free.parent[v] < 0 ? free.origin[v] : result.x[free.parent[v]];
      rims += (result.x[v] - base).norm() > free.radius[v] * (1 - 1e-6);
    }
  }
  // The cases the solve is for did occur.
  CHECK(kinks > 0);
  CHECK(rims > 0);
}

TEST_CASE("FixedChoiceObjective: every waypoint it gives is within its robot's reach") {
  const hedge::Scenario s = hedge::test::LoadShipped("three_robots.yaml");
  const hedge::PolicyTree pt = hedge::ReactivePolicy(s);
  const Surrogate sur = SurrogateOf(s, pt.tree, pt.policy);
  hedge::internal::FixedChoiceObjective objective(sur.free, sur.terms);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> coord(-20.0, 20.0);  // far beyond the first fold
  std::vector<double> x(objective.NumParameters());
  for (double& v : x) v = coord(rng);
  std::vector<Eigen::Vector2d> positions(sur.free.index.size());
  objective.Positions(x.data(), &positions);
  for (std::size_t v = 0; v < positions.size(); ++v) {
    const Eigen::Vector2d base =
        sur.free.parent[v] < 0 ? sur.free.origin[v] : positions[sur.free.parent[v]];
    CHECK((positions[v] - base).norm() <= sur.free.radius[v] * (1 + 1e-15));
  }
}

TEST_CASE("Repair: a waypoint pushed out of its disc comes back in; one inside stays put") {
  for (const char* file : {"thesis_fig14.yaml", "three_robots.yaml"}) {
    CAPTURE(file);
    const hedge::Scenario s = hedge::test::LoadShipped(file);
    hedge::PolicyTree pt = hedge::ReactivePolicy(s);
    REQUIRE(hedge::IsDrivable(s, pt.tree, pt.policy, nullptr));
    const hedge::Policy drivable = pt.policy;
    // Every root waypoint (of robot 0) pushed to three times its reach in some direction.
    const int root = pt.tree.decision_nodes().front();
    const Eigen::Vector2d from = hedge::PositionAt(s, pt.tree, pt.policy, root, 0);
    const double radius = hedge::ReachRadius(s, pt.tree, root, 0);
    Eigen::Vector2d& w = pt.policy.waypoint(pt.tree.node(root).decision_index, 0);
    const Eigen::Vector2d direction = Eigen::Vector2d(0.6, 0.8);
    w = from + 3.0 * radius * direction;
    REQUIRE_FALSE(hedge::IsDrivable(s, pt.tree, pt.policy, nullptr));
    REQUIRE(hedge::internal::Repair(s, pt.tree, hedge::internal::ScopeOf(pt.tree, 0), &pt.policy));
    CHECK(hedge::IsDrivable(s, pt.tree, pt.policy, nullptr));
    // The projection onto the disc: on the circle, in the direction it was pushed.
    const Eigen::Vector2d repaired = pt.policy.waypoint(pt.tree.node(root).decision_index, 0);
    CHECK((repaired - (from + radius * direction)).norm() <= 1e-12 * (1 + radius));
    // Nothing else moved: every other waypoint was inside already (robot 0's later waypoints
    // may be pulled along only if they left their discs, which they did not: each is stored
    // absolutely and its disc is centred on the repaired parent).
    for (std::size_t v = 0; v < drivable.waypoints.size(); ++v) {
      if (v == static_cast<std::size_t>(pt.tree.node(root).decision_index * s.num_robots()))
        continue;
      const bool robot0 = v % s.num_robots() == 0;
      if (!robot0) CHECK(pt.policy.waypoints[v] == drivable.waypoints[v]);
    }
  }
}

TEST_CASE("Repair: a drivable policy is left exactly as it is") {
  const hedge::Scenario s = hedge::test::LoadShipped("four_robots.yaml");
  hedge::PolicyTree pt = hedge::ReactivePolicy(s);
  const hedge::Policy before = pt.policy;
  REQUIRE(hedge::internal::Repair(s, pt.tree, hedge::internal::ScopeOf(pt.tree, 0), &pt.policy));
  CHECK(pt.policy.waypoints == before.waypoints);
}

TEST_CASE("PolicyOnTree: a rule-built policy on the shared tree is BuildPolicy's, or refused") {
  // thesis_exp1: nobody can reach a destination before the last checkpoint, so the straight and
  // reactive policies build the tree without finish rules; early_finish: they send robots to
  // finish, so their trees differ and PolicyOnTree must refuse.
  for (const char* file : {"thesis_exp1.yaml", "four_robots.yaml", "early_finish.yaml"}) {
    CAPTURE(file);
    const hedge::Scenario s = hedge::LoadScenarioFile(std::string(HEDGE_SCENARIO_DIR) + "/" + file);
    const hedge::BeliefTree shared = hedge::BeliefTree::Build(s, {});
    std::vector<int> target(s.num_robots());
    for (int i = 0; i < s.num_robots(); ++i) target[i] = i % s.num_destinations();
    hedge::PolicyTree reactive = hedge::ReactivePolicy(s);
    reactive.policy.routes.clear();  // the rule decides waypoints only
    const std::pair<hedge::PolicyTree, hedge::MoveRule> cases[] = {
        {hedge::StraightPolicy(s, target), hedge::internal::StraightRule(s, target)},
        {reactive, hedge::internal::ReactiveRule(s)}};
    for (const auto& [built, rule] : cases) {
      bool finishes = false;
      for (const hedge::BeliefNode& node : built.tree.nodes()) finishes |= node.finishing != 0;
      hedge::Policy policy;
      const bool on_shared = hedge::internal::PolicyOnTree(s, shared, rule, &policy);
      CHECK(on_shared == !finishes);
      CHECK(finishes == (std::string(file) == "early_finish.yaml"));
      if (!on_shared) continue;
      CHECK(built.tree.num_nodes() == shared.num_nodes());
      CHECK(built.tree.decision_nodes() == shared.decision_nodes());
      CHECK(built.tree.outcome_nodes() == shared.outcome_nodes());
      CHECK(policy.num_robots == built.policy.num_robots);
      CHECK(policy.waypoints == built.policy.waypoints);
    }
  }
}

// The finish-order search re-plans only the subtree of the knowledge state whose order a trial
// changes, and counts the rest of the plan at its old value. That holds when Rebuild applies the
// trial's orders (looked up through a trie of the keys) and leaves every other knowledge state
// as it was: checked here for every trial the search would make on planned missions with early
// finishes, against a whole evaluation and keys compared in full.
namespace {

// The subtree of `a` at decision nodes `a_nodes` (ScopeOf's order) and that of `b` at `b_nodes`
// are the same knowledge states with the same waypoints, orders and share of the reward.
void CheckSameSubtree(const hedge::Scenario& a_scenario, const hedge::PolicyTree& a,
                      const std::vector<int>& a_nodes, const hedge::Scenario& b_scenario,
                      const hedge::PolicyTree& b, const std::vector<int>& b_nodes) {
  REQUIRE(a_nodes.size() == b_nodes.size());
  for (std::size_t w = 0; w < a_nodes.size(); ++w) {
    const hedge::BeliefNode &x = a.tree.node(a_nodes[w]), &y = b.tree.node(b_nodes[w]);
    hedge::test::CheckSameKnowledgeState(x, y);
    for (int i = 0; i < a.tree.num_robots(); ++i) {
      if (!hedge::Contains(x.alive, i)) continue;
      CHECK(a.tree.FinishDestination(x.id, i) == b.tree.FinishDestination(y.id, i));
      CHECK(a.policy.waypoint(x.decision_index, i) == b.policy.waypoint(y.decision_index, i));
    }
  }
  const double a_share = hedge::internal::ScopeValue(a_scenario, a.tree, a.policy,
                                                     hedge::internal::ScopeOf(a.tree, a_nodes[0]));
  const double b_share = hedge::internal::ScopeValue(b_scenario, b.tree, b.policy,
                                                     hedge::internal::ScopeOf(b.tree, b_nodes[0]));
  CHECK(b_share == doctest::Approx(a_share).epsilon(1e-12));
}

}  // namespace

TEST_CASE("Rebuild: an order changed at one knowledge state changes only its subtree") {
  using hedge::internal::KeyOf;
  using hedge::internal::OrdersByKey;
  using hedge::internal::OrdersOf;
  std::mt19937 rng(2026);
  std::vector<hedge::Scenario> missions = {hedge::test::LoadShipped("early_finish.yaml")};
  for (int serial = 0; serial < 4; ++serial) {
    missions.push_back(
        hedge::test::RandomScenario(rng, 3, 3, 3, serial, hedge::test::WithinReachStyle()));
  }
  // Two checkpoints: most trials are at the last interval.
  missions.push_back(hedge::test::RandomScenario(rng, 4, 3, 2, 0, hedge::test::WithinReachStyle()));
  const hedge::Planner::Options options;
  int trials = 0, changed_orders = 0, in_place_trials = 0, own_tree_trials = 0;
  for (const hedge::Scenario& s : missions) {
    CAPTURE(s.name);
    const hedge::Planner::Plan plan = hedge::Planner(options).Solve(s);
    const hedge::PolicyTree pt{plan.tree, plan.policy};
    const OrdersByKey orders = OrdersOf(pt.tree);
    const hedge::internal::EvaluateRequest whole;
    const double value = hedge::internal::EvaluatePolicy(s, pt.tree, pt.policy, whole);
    auto share = [&](const hedge::PolicyTree& of, int node) {
      return hedge::internal::ScopeValue(s, of.tree, of.policy,
                                         hedge::internal::ScopeOf(of.tree, node));
    };
    for (int id : pt.tree.decision_nodes()) {
      const hedge::BeliefNode& node = pt.tree.node(id);
      if (node.probability <= 0.0) continue;
      const std::vector<hedge::RobotSet> key = KeyOf(pt.tree, id);
      for (int i = 0; i < s.num_robots(); ++i) {
        if (!hedge::Contains(node.alive, i)) continue;
        const Eigen::Vector2d x = hedge::PositionAt(s, pt.tree, pt.policy, id, i);
        const double radius = hedge::ReachRadius(s, pt.tree, id, i);
        for (int d = -1; d < s.num_destinations(); ++d) {
          if (d == pt.tree.FinishDestination(id, i)) continue;
          if (d >= 0 && (hedge::Contains(node.closed, d) ||
                         (s.destinations[d].position - x).norm() > radius)) {
            continue;
          }
          OrdersByKey trial = orders;
          auto& list = trial[key];
          std::erase_if(list, [&](const hedge::FinishOrder& o) {
            return o.robot == i || o.destination == d;
          });
          if (d >= 0) list.push_back({i, d});
          const std::vector<hedge::FinishOrder> wanted = list;
          if (list.empty()) trial.erase(key);
          const hedge::PolicyTree candidate = hedge::internal::Rebuild(s, options, pt, trial);
          ++trials;
          // The same knowledge state in the new tree, by its whole key.
          int at = -1;
          for (int c : candidate.tree.decision_nodes()) {
            if (KeyOf(candidate.tree, c) == key) at = c;
          }
          REQUIRE(at >= 0);
          // Every order outside the subtree is kept, and the trial's own order is applied.
          const OrdersByKey rebuilt = OrdersOf(candidate.tree);
          auto below = [&](const std::vector<hedge::RobotSet>& other) {
            return other.size() > key.size() && std::equal(key.begin(), key.end(), other.begin());
          };
          for (const auto& [k, want] : trial) {
            if (below(k)) continue;
            const auto got = rebuilt.find(k);
            REQUIRE(got != rebuilt.end());
            CHECK(got->second.size() == want.size());
            for (const hedge::FinishOrder& o : want) {
              CHECK(std::any_of(got->second.begin(), got->second.end(), [&](const auto& g) {
                return g.robot == o.robot && g.destination == o.destination;
              }));
            }
          }
          for (const auto& entry : rebuilt) {
            if (!below(entry.first)) CHECK(trial.contains(entry.first));
          }
          // The rest of the plan is worth what it was.
          const double rest = value - share(pt, id);
          const double new_rest =
              hedge::internal::EvaluatePolicy(s, candidate.tree, candidate.policy, whole) -
              share(candidate, at);
          CHECK(new_rest == doctest::Approx(rest).epsilon(1e-12));
          // The search's cheaper trials give Rebuild's subtree: in place at the last interval,
          // as a tree of its own deeper.
          const std::vector<int> subtree =
              hedge::internal::ScopeOf(candidate.tree, at).decision_nodes;
          if (node.checkpoint == s.num_checkpoints() - 1) {
            hedge::PolicyTree in_place = pt;
            hedge::internal::SetLastOrders(s, id, wanted, &in_place);
            CheckSameSubtree(s, candidate, subtree, s, in_place,
                             hedge::internal::ScopeOf(in_place.tree, id).decision_nodes);
            ++in_place_trials;
          } else {
            const hedge::Scenario at_node = hedge::internal::ScenarioBelow(s, pt, id);
            const hedge::PolicyTree own =
                hedge::internal::RebuildBelow(at_node, options, pt, trial, id);
            CheckSameSubtree(s, candidate, subtree, at_node, own, own.tree.decision_nodes());
            ++own_tree_trials;
          }
          changed_orders += d >= 0;
        }
      }
    }
  }
  // Trials of both kinds were made (sending a robot to finish, and stopping one).
  MESSAGE(trials, " trials, ", changed_orders, " sending a robot to finish, ", in_place_trials,
          " in place");
  CHECK(trials > 20);
  CHECK(in_place_trials > 0);
  CHECK(own_tree_trials > 0);
  CHECK(changed_orders > 0);
  CHECK(trials > changed_orders);
}

TEST_CASE("ParallelFor: an exception in any share reaches the caller once every share has ended") {
  // Index i runs on thread i % 2; the throwing index ends its own share only.
  for (const int throwing : {0, 3}) {
    CAPTURE(throwing);
    std::vector<std::atomic<int>> ran(10);
    auto body = [&](int i) {
      ++ran[i];
      if (i == throwing) throw std::runtime_error("share failed");
    };
    CHECK_THROWS_WITH_AS(hedge::internal::ParallelFor(10, 2, body), "share failed",
                         std::runtime_error);
    for (int i = 0; i < 10; ++i) {
      CAPTURE(i);
      const bool same_share = i % 2 == throwing % 2;
      CHECK(ran[i] == (!same_share || i <= throwing ? 1 : 0));
    }
  }
}

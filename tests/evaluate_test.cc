#include "hedge/evaluate.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include <doctest/doctest.h>

#include "hedge/baselines.h"
#include "hedge/belief_tree.h"
#include "hedge/io/scenario_file.h"
#include "hedge/planner.h"
#include "hedge/policy.h"
#include "hedge/simulate.h"
#include "test_support.h"

namespace {

// Thesis experiment 1 (Figure 5), built in code so this test does not depend on the loader.
hedge::Scenario Experiment1() {
  hedge::Scenario s;
  s.name = "thesis-experiment-1";
  s.checkpoints = {5.0};
  const double rate = std::log(2.0) / 5.0;
  s.robots = {{"r1", {0.0, 10.0}, 1.0, rate}, {"r2", {10.0, 10.0}, 1.0, rate}};
  s.destinations = {{"d1", {-10.0, 0.0}, 10.0}, {"d2", {10.0, 0.0}, 15.0}};
  return s;
}

// Figure 14's setup: four checkpoints, different rates.
hedge::Scenario Figure14() {
  hedge::Scenario s = Experiment1();
  s.checkpoints = {2.0, 3.0, 4.8, 6.0};
  s.robots[0].failure_rate = std::log(2.0) / 6.0;
  s.robots[1].failure_rate = std::log(10.0 / 3.0) / 6.0;
  return s;
}

Eigen::Vector2d RandomInDisc(std::mt19937& rng, const Eigen::Vector2d& center, double radius) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double r = radius * std::sqrt(unit(rng));
  const double a = 2.0 * M_PI * unit(rng);
  return center + r * Eigen::Vector2d(std::cos(a), std::sin(a));
}

hedge::Policy RandomPolicy(const hedge::Scenario& s, const hedge::BeliefTree& tree,
                           std::mt19937& rng) {
  hedge::Policy policy = hedge::StraightPolicy(s, std::vector<int>(s.num_robots(), 0)).policy;
  for (int id : tree.decision_nodes()) {
    const hedge::BeliefNode& node = tree.node(id);
    for (int i = 0; i < s.num_robots(); ++i) {
      if (!hedge::Contains(node.alive, i)) continue;
      policy.waypoint(node.decision_index, i) = RandomInDisc(
          rng, hedge::PositionAt(s, tree, policy, id, i), hedge::ReachRadius(s, tree, id, i));
    }
  }
  return policy;
}

double Psi(const hedge::Scenario& s, int d, double arrival) {
  return s.destinations[d].reward - s.time_cost * arrival;
}

}  // namespace

TEST_CASE("Evaluate: never-switch on experiment 1 is the thesis' equation (11)") {
  const hedge::Scenario s = Experiment1();
  const auto [tree, policy] = hedge::StraightPolicy(s, {0, 1});
  const double p = 0.5;
  // p1 psi(d1, |d1 - r1|) + p2 psi(d2, |d2 - r2|): each robot's straight-line time.
  const double eq11 = p * Psi(s, 0, std::hypot(10.0, 10.0)) + p * Psi(s, 1, 10.0);
  CHECK(hedge::Evaluate(s, tree, policy).expected_reward == doctest::Approx(eq11).epsilon(1e-12));
  CHECK(eq11 == doctest::Approx(0.4289).epsilon(1e-4));  // the "about 0.429"
}

TEST_CASE(
    "Evaluate: one checkpoint equals the best of the thesis' four strategies at any waypoints") {
  // For k = 1 the expected reward at waypoints (q1, q2) is the best, over the final assignment
  // and each lone survivor's destination, of equations (11)-(14) generalised to any q.
  const hedge::Scenario s = Experiment1();
  const hedge::BeliefTree tree = hedge::BeliefTree::Build(s);
  std::mt19937 rng(7);
  const double p1 = std::exp(-s.robots[0].failure_rate.rate() * 5.0);
  const double p2 = std::exp(-s.robots[1].failure_rate.rate() * 5.0);
  for (int trial = 0; trial < 200; ++trial) {
    const hedge::Policy policy = RandomPolicy(s, tree, rng);
    const Eigen::Vector2d q1 = policy.waypoint(0, 0), q2 = policy.waypoint(0, 1);
    auto leg = [&](const Eigen::Vector2d& q, int d) {
      return Psi(s, d, 5.0 + (s.destinations[d].position - q).norm());
    };
    const double both = std::max(leg(q1, 0) + leg(q2, 1), leg(q1, 1) + leg(q2, 0));
    const double only1 = std::max(leg(q1, 0), leg(q1, 1));
    const double only2 = std::max(leg(q2, 0), leg(q2, 1));
    const double expected = p1 * p2 * both + p1 * (1 - p2) * only1 + (1 - p1) * p2 * only2;
    CHECK(hedge::Evaluate(s, tree, policy).expected_reward ==
          doctest::Approx(expected).epsilon(1e-12));
  }
}

TEST_CASE("Evaluate: the gradient matches central finite differences") {
  const hedge::Scenario s = Figure14();
  const hedge::BeliefTree tree = hedge::BeliefTree::Build(s);
  std::mt19937 rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    hedge::Policy policy = RandomPolicy(s, tree, rng);
    const hedge::ValueAndGradient vg = hedge::ExpectedRewardAndGradient(s, tree, policy);
    CHECK(vg.value ==
          doctest::Approx(hedge::Evaluate(s, tree, policy).expected_reward).epsilon(1e-14));
    REQUIRE(vg.gradient.size() == policy.waypoints.size());
    const double h = 1e-6;
    for (std::size_t w = 0; w < policy.waypoints.size(); ++w) {
      for (int axis = 0; axis < 2; ++axis) {
        hedge::Policy plus = policy, minus = policy;
        plus.waypoints[w][axis] += h;
        minus.waypoints[w][axis] -= h;
        const double numeric = (hedge::Evaluate(s, tree, plus).expected_reward -
                                hedge::Evaluate(s, tree, minus).expected_reward) /
                               (2 * h);
        CAPTURE(w);
        CAPTURE(axis);
        CHECK(vg.gradient[w][axis] == doctest::Approx(numeric).epsilon(1e-6).scale(1.0));
      }
    }
  }
}

TEST_CASE("Evaluate: outcomes are the leaves with survivors and add up to the expected reward") {
  const hedge::Scenario s = Figure14();
  const hedge::BeliefTree tree = hedge::BeliefTree::Build(s);
  std::mt19937 rng(3);
  const hedge::Policy policy = RandomPolicy(s, tree, rng);
  const hedge::Evaluation e = hedge::Evaluate(s, tree, policy);
  REQUIRE(e.outcomes.size() == tree.outcome_nodes().size());
  double total = 0.0, probability = 0.0;
  for (std::size_t o = 0; o < e.outcomes.size(); ++o) {
    const hedge::Outcome& outcome = e.outcomes[o];
    const hedge::BeliefNode& node = tree.node(outcome.node);
    CHECK(outcome.node == tree.outcome_nodes()[o]);
    CHECK(outcome.probability == node.probability);
    CHECK(static_cast<int>(outcome.routes.size()) == hedge::Count(node.alive));
    double contribution = 0.0;
    for (const hedge::Route& route : outcome.routes) {
      // Counted iff alive at tau_k: survival from the node's checkpoint to the last.
      const double report =
          std::exp(-s.robots[route.robot].failure_rate.rate() * (6.0 - node.time));
      CHECK(route.completion_probability ==
            doctest::Approx(node.probability * report).epsilon(1e-12));
      const Eigen::Vector2d x = hedge::PositionAt(s, tree, policy, node.id, route.robot);
      const double arrival = node.time + (s.destinations[route.destination].position - x).norm();
      CHECK(route.arrival == doctest::Approx(arrival).epsilon(1e-12));
      CHECK(route.reward == doctest::Approx(Psi(s, route.destination, arrival)).epsilon(1e-12));
      contribution += route.completion_probability * route.reward;
    }
    CHECK(outcome.contribution == doctest::Approx(contribution).epsilon(1e-12));
    total += outcome.contribution;
    probability += outcome.probability;
  }
  CHECK(e.expected_reward == doctest::Approx(total).epsilon(1e-12));
  CHECK(probability <= 1.0 + 1e-12);
}

TEST_CASE("StraightPolicy: heads for the target at full speed and stops on arrival") {
  hedge::Scenario s = Figure14();
  s.robots[1].speed = 3.0;  // reaches d2 (10 away) at 10/3, in the interval (3, 4.8]
  const auto [tree, policy] = hedge::StraightPolicy(s, {0, 1});
  CHECK(hedge::IsDrivable(s, tree, policy, nullptr));
  // r2 is sent to finish at the node at tau_2 = 3 where both are alive, so the chain of
  // decision nodes stops there: 3 decision nodes (t = 0, 2, 3) instead of 4.
  CHECK(tree.num_decision_nodes() == 3);
  const int at_tau2 = tree.decision_nodes().back();
  CHECK(tree.node(at_tau2).checkpoint == 2);
  CHECK(tree.FinishDestination(at_tau2, 1) == 1);
  CHECK(tree.FinishDestination(at_tau2, 0) == -1);
  const Eigen::Vector2d r1 = policy.waypoint(tree.node(tree.decision_nodes()[1]).decision_index, 0);
  const double travelled = 3.0;  // tau_2 at speed 1
  CHECK((r1 - s.robots[0].start).norm() == doctest::Approx(travelled).epsilon(1e-12));
}

TEST_CASE("IsDrivable: names a waypoint outside its disc") {
  const hedge::Scenario s = Experiment1();
  auto [tree, policy] = hedge::StraightPolicy(s, {0, 1});
  policy.waypoint(0, 1) = Eigen::Vector2d(10.0, 4.0);  // 6 away, reach 5
  std::string why;
  REQUIRE_FALSE(hedge::IsDrivable(s, tree, policy, &why));
  CHECK(why.find('\n') == std::string::npos);  // one problem, one line
  CHECK(why.find("robot r2 moves to a waypoint 6 away but can reach only 5") != std::string::npos);
  CHECK_FALSE(hedge::IsDrivable(s, tree, policy, nullptr));
}

TEST_CASE("Evaluate: a policy that does not fit its tree is an error naming the mismatch") {
  const hedge::Scenario s = Figure14();
  const auto [tree, policy] = hedge::StraightPolicy(s, {0, 1});
  auto throws_naming = [&](const hedge::BeliefTree& t, const hedge::Policy& p,
                           const std::string& what) {
    for (int f = 0; f < 3; ++f) {
      try {
        if (f == 0) hedge::Evaluate(s, t, p);
        if (f == 1) hedge::ExpectedRewardAndGradient(s, t, p);
        if (f == 2) hedge::IsDrivable(s, t, p, nullptr);
        FAIL("accepted a policy with " << what);
      } catch (const std::invalid_argument& e) {
        CHECK_MESSAGE(std::string(e.what()).find(what) != std::string::npos, e.what());
      }
    }
  };
  CHECK(hedge::PolicyFits(s, tree, policy, nullptr));

  hedge::Policy short_policy = policy;
  short_policy.waypoints.pop_back();
  std::string why;
  CHECK_FALSE(hedge::PolicyFits(s, tree, short_policy, &why));
  CHECK_MESSAGE(why.find("waypoints") != std::string::npos, why);
  CHECK_FALSE(hedge::PolicyFits(s, tree, short_policy, nullptr));
  throws_naming(tree, short_policy, "waypoints");

  // A tree of one checkpoint less: the policy has waypoints for nodes it lacks.
  hedge::Scenario fewer = s;
  fewer.checkpoints.pop_back();
  throws_naming(hedge::StraightPolicy(fewer, {0, 1}).tree, policy, "waypoints");
  // A tree of a scenario with more checkpoints reads checkpoint times the scenario lacks.
  hedge::Scenario more = s;
  more.checkpoints.push_back(7.0);
  const auto [longer_tree, longer_policy] = hedge::StraightPolicy(more, {0, 1});
  throws_naming(longer_tree, longer_policy, "checkpoint");

  const std::size_t num_routes = tree.outcome_nodes().size() * s.num_robots();
  hedge::Policy routes = policy;
  routes.routes.assign(num_routes - 1, -1);
  throws_naming(tree, routes, "policy.routes has");
  // Both survivors sent to d1 at the last checkpoint's all-alive outcome: taken twice.
  routes.routes.assign(num_routes, -1);
  for (std::size_t o = 0; o < tree.outcome_nodes().size(); ++o) {
    if (tree.node(tree.outcome_nodes()[o]).kind != hedge::NodeKind::kFinal) continue;
    routes.routes[o * 2] = routes.routes[o * 2 + 1] = 0;
    break;
  }
  throws_naming(tree, routes, "taken by one robot only");
  routes.routes.assign(num_routes, 5);  // no destination 5
  throws_naming(tree, routes, "= 5");
}

// Issue 13's case (tests/test_support.h): one-to-one, the slow robot must take a task it
// reaches at t = 100.
using hedge::test::FastAndSlowPair;

TEST_CASE("robots_may_idle: the slow robot stays put instead of earning -85") {
  for (const std::vector<double>& checkpoints :
       {std::vector<double>{}, std::vector<double>{0.5}, std::vector<double>{0.5, 3.0}}) {
    CAPTURE(checkpoints.size());
    // Fast: 10 away at speed 10, t = 1, psi = 14. Slow: t = 100, psi = -85.
    const hedge::Plan forced = hedge::Planner().Solve(FastAndSlowPair(false, checkpoints));
    CHECK(forced.evaluation.expected_reward == doctest::Approx(14.0 - 85.0).epsilon(1e-9));
    const hedge::Plan idle = hedge::Planner().Solve(FastAndSlowPair(true, checkpoints));
    CHECK(idle.evaluation.expected_reward == doctest::Approx(14.0).epsilon(1e-9));
    // The baselines follow the same rule at their leaves.
    const hedge::Scenario s = FastAndSlowPair(true, checkpoints);
    const hedge::PolicyTree reactive = hedge::ReactivePolicy(s);
    CHECK(hedge::Evaluate(s, reactive.tree, reactive.policy).expected_reward ==
          doctest::Approx(14.0).epsilon(1e-9));
  }
}

TEST_CASE(
    "robots_may_idle: a lone survivor idles when every destination's expected reward is negative") {
  // One robot, 20 from a destination paying 10 (psi = -10), reported at tau_1 = 5 if it
  // survives (it arrives after tau_k): -10 p one-to-one, 0 when it may idle. Paying 30 instead
  // (psi = +10), it goes either way: 10 p.
  const double rate = 0.1, p = std::exp(-rate * 5.0);
  for (const bool may_idle : {false, true}) {
    for (const double reward : {10.0, 30.0}) {
      CAPTURE(may_idle);
      CAPTURE(reward);
      hedge::Scenario s;
      s.checkpoints = {5.0};
      s.robots = {{"r", {0, 0}, 1.0, rate}};
      s.destinations = {{"d", {20, 0}, reward}};
      s.robots_may_idle = may_idle;
      const hedge::BeliefTree tree = hedge::BeliefTree::Build(s);
      hedge::Policy policy;
      policy.num_robots = 1;
      const double psi = reward - 20.0;
      const double expected = may_idle && psi < 0 ? 0.0 : p * psi;
      const hedge::Evaluation evaluation = hedge::Evaluate(s, tree, policy);
      CHECK(evaluation.expected_reward == doctest::Approx(expected).epsilon(1e-12));
      REQUIRE(evaluation.outcomes.size() == 1);
      CHECK(evaluation.outcomes[0].routes.size() == (expected == 0.0 ? 0u : 1u));
      hedge::Simulator::Options options;
      options.trials = 20'000;
      const hedge::SimulationSummary summary = hedge::Simulate(s, tree, policy, options);
      CHECK(std::abs(summary.mean - expected) <= 4 * summary.standard_error + 1e-12);
    }
  }
}

TEST_CASE("robots_may_idle: simulator and evaluator agree on plans and baselines with idling") {
  // The thesis' experiments have negative psi (10 - 14.1 for r1 to d1 in experiment 1), so the
  // option changes their plans; the simulator must still agree with the exact value.
  for (const char* file : {"thesis_exp1.yaml", "thesis_fig14.yaml", "three_robots.yaml"}) {
    CAPTURE(file);
    hedge::Scenario s = hedge::LoadScenarioFile(std::string(HEDGE_SCENARIO_DIR) + "/" + file);
    const double one_to_one = hedge::Planner().Solve(s).evaluation.expected_reward;
    s.robots_may_idle = true;
    const hedge::Plan plan = hedge::Planner().Solve(s);
    // Idling only adds choices: the best plan cannot get worse.
    CHECK(plan.evaluation.expected_reward >= one_to_one - 1e-9);
    std::vector<hedge::PolicyTree> policies;
    policies.push_back({plan.tree, plan.policy});
    policies.push_back(hedge::ReactivePolicy(s));
    policies.push_back(hedge::FixedPolicy(s));
    policies.push_back(hedge::TowardPolicy(s, 0, 0));
    for (const hedge::PolicyTree& pt : policies) {
      const double exact = hedge::Evaluate(s, pt.tree, pt.policy).expected_reward;
      hedge::Simulator::Options options;
      options.trials = 200'000;
      options.seed = 11;
      const hedge::SimulationSummary summary = hedge::Simulate(s, pt.tree, pt.policy, options);
      CHECK(std::abs(summary.mean - exact) <= 4 * summary.standard_error + 1e-12);
    }
  }
}

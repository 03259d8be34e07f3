#include "hedge/baselines.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <doctest/doctest.h>

#include "hedge/evaluate.h"
#include "hedge/planner.h"
#include "hedge/simulate.h"

#include "test_support.h"

namespace {

using hedge::test::LoadShipped;
using hedge::test::ShippedScenarios;
using hedge::test::BruteForceAssignment;



int Index(const hedge::Scenario& s, const std::string& robot) {
  for (int i = 0; i < s.num_robots(); ++i) if (s.robots[i].name == robot) return i;
  return -1;
}

}  // namespace

TEST_CASE("BaselineKind: ToString and ParseBaselineKind round-trip") {
  for (auto kind : {hedge::BaselineKind::kReactive, hedge::BaselineKind::kFixed,
                    hedge::BaselineKind::kStraight}) {
    CHECK(hedge::ParseBaselineKind(hedge::ToString(kind)) == kind);
  }
  CHECK_THROWS_WITH_AS(hedge::ParseBaselineKind("greedy"), doctest::Contains("'greedy'"),
                       std::invalid_argument);
}

TEST_CASE("ParseBaseline: round-trips BaselineName and names what is wrong") {
  const hedge::Scenario s = LoadShipped("thesis_exp1.yaml");
  for (const char* text : {"reactive", "fixed", "straight:r1=d2", "straight:r2=d1"}) {
    CHECK(hedge::BaselineName(s, hedge::ParseBaseline(s, text)) == text);
  }
  const hedge::Baseline straight = hedge::ParseBaseline(s, "straight:r2=d1");
  CHECK(straight.kind == hedge::BaselineKind::kStraight);
  CHECK(straight.robot == 1);
  CHECK(straight.destination == 0);
  CHECK_THROWS_WITH_AS(hedge::ParseBaseline(s, "straight:r9=d1"),
                       doctest::Contains("no robot named 'r9'"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(hedge::ParseBaseline(s, "straight:r1=d7"),
                       doctest::Contains("no destination named 'd7'"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(hedge::ParseBaseline(s, "straight"), doctest::Contains("ROBOT=DESTINATION"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(hedge::ParseBaseline(s, "straight:r1"), doctest::Contains("ROBOT=DESTINATION"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(hedge::ParseBaseline(s, "fixed:r1"), doctest::Contains("takes no argument"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(hedge::ParseBaseline(s, "greedy"), doctest::Contains("unknown policy 'greedy'"),
                       std::invalid_argument);
}

TEST_CASE("StandardBaselines: straight for every pair only while the pairs are few") {
  const hedge::Scenario two = LoadShipped("thesis_exp1.yaml");
  CHECK(hedge::StandardBaselines(two).size() == 2 + 4);
  CHECK(hedge::StandardBaselines(two, 3).size() == 2);
}

TEST_CASE("Thesis experiment 1: never-switch is equation (11) and the plan beats reactive and fixed") {
  const hedge::Scenario s = LoadShipped("thesis_exp1.yaml");
  // Equation (11) with p = 0.5 (survive tau = 5 at rate log(2)/5), psi(d, t) = M_d - t.
  const Eigen::Vector2d r1(0, 10), r2(10, 10), d1(-10, 0), d2(10, 0);
  const double p = 0.5;
  const double eq11 = p * (10.0 - (d1 - r1).norm()) + p * (15.0 - (d2 - r2).norm());
  CHECK(eq11 == doctest::Approx(0.4289).epsilon(1e-3));
  const hedge::PolicyTree fixed = hedge::FixedPolicy(s);
  const hedge::PolicyTree reactive = hedge::ReactivePolicy(s);
  const double fixed_value = hedge::Evaluate(s, fixed.tree, fixed.policy).expected_reward;
  const double reactive_value = hedge::Evaluate(s, reactive.tree, reactive.policy).expected_reward;
  CHECK(fixed_value == doctest::Approx(eq11).epsilon(1e-12));
  // Replanning at tau_1 changes nothing here: from their straight-line positions, r1 keeps d1
  // whether r2 lives or not.
  CHECK(reactive_value == doctest::Approx(eq11).epsilon(1e-12));
  const double plan = hedge::Planner().Solve(s).evaluation.expected_reward;
  CHECK(plan == doctest::Approx(0.660).epsilon(1e-3));
  CHECK(plan > reactive_value + 0.2);
  CHECK(plan > fixed_value + 0.2);
}

TEST_CASE("ReactivePolicy: when nobody can fail it earns the plain optimal assignment") {
  hedge::Scenario square;
  square.checkpoints = {2.0, 4.0, 7.0};
  square.time_cost = 0.7;
  square.robots = {{"a", {0, 0}, 1.0, 0.0}, {"b", {10, 0}, 2.0, 0.0}, {"c", {5, 9}, 0.5, 0.0}};
  square.destinations = {{"x", {1, 5}, 9.0}, {"y", {12, 3}, 14.0}, {"z", {6, 6}, 11.0},
                         {"w", {-4, 2}, 6.0}};
  hedge::Scenario spare = square;
  spare.destinations.resize(2);
  for (const hedge::Scenario& s : {square, spare}) {
    const hedge::PolicyTree pt = hedge::ReactivePolicy(s);
    const double expected = BruteForceAssignment(s);
    CHECK(hedge::Evaluate(s, pt.tree, pt.policy).expected_reward ==
          doctest::Approx(expected).epsilon(1e-9));
    hedge::Simulator::Options options;
    options.trials = 10'000;
    const hedge::SimulationSummary summary = hedge::Simulate(s, pt.tree, pt.policy, options);
    CHECK(summary.mean == doctest::Approx(expected).epsilon(1e-9));
    CHECK(summary.standard_error < 1e-9);
  }
}

TEST_CASE("StraightTowardPolicy: the named robot heads for its destination at full speed throughout") {
  const hedge::Scenario s = LoadShipped("thesis_fig14.yaml");
  const int r1 = Index(s, "r1");
  const hedge::PolicyTree pt = hedge::BuildBaseline(s, hedge::ParseBaseline(s, "straight:r1=d1"));
  const Eigen::Vector2d d1 = s.destinations[0].position;
  const Eigen::Vector2d start = s.robots[r1].start;
  for (int id : pt.tree.decision_nodes()) {
    const hedge::BeliefNode& node = pt.tree.node(id);
    if (!hedge::Contains(node.alive, r1)) continue;
    CAPTURE(id);
    // Straight at full speed: the waypoint at tau_{j+1} is that far along the line to d1.
    const Eigen::Vector2d w = pt.policy.waypoint(node.decision_index, r1);
    const double along = std::min((d1 - start).norm(), s.CheckpointTime(node.checkpoint + 1));
    CHECK((w - (start + along * (d1 - start).normalized())).norm() < 1e-9);
  }
  for (std::size_t o = 0; o < pt.tree.outcome_nodes().size(); ++o) {
    const hedge::BeliefNode& node = pt.tree.node(pt.tree.outcome_nodes()[o]);
    if (hedge::Contains(node.alive, r1)) CHECK(pt.policy.routes[o * s.num_robots() + r1] == 0);
  }
}

TEST_CASE("FixedPolicy: every robot keeps its initial destination except a lone survivor") {
  const hedge::Scenario s = LoadShipped("thesis_exp3.yaml");
  // From the starts: r1 -> d1 (10 - 14.1) and r2 -> d2 (15 - 10) beat the swap.
  const hedge::PolicyTree pt = hedge::FixedPolicy(s);
  const int n = s.num_robots();
  for (std::size_t o = 0; o < pt.tree.outcome_nodes().size(); ++o) {
    const hedge::BeliefNode& node = pt.tree.node(pt.tree.outcome_nodes()[o]);
    if (node.kind != hedge::NodeKind::kFinal) continue;
    CHECK(pt.policy.routes[o * n + 0] == 0);
    CHECK(pt.policy.routes[o * n + 1] == 1);
  }
  for (int id : pt.tree.decision_nodes()) {
    const hedge::BeliefNode& node = pt.tree.node(id);
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector2d w = pt.policy.waypoint(node.decision_index, i);
      const Eigen::Vector2d d = s.destinations[i].position, r = s.robots[i].start;
      CHECK((w - (r + s.CheckpointTime(node.checkpoint + 1) * (d - r).normalized())).norm() < 1e-9);
    }
  }
}

TEST_CASE("Baselines: at every outcome min(alive, open) robots get distinct open destinations") {
  for (const std::string& file : ShippedScenarios()) {
    const hedge::Scenario s = LoadShipped(file);
    for (const hedge::Baseline& b : hedge::StandardBaselines(s)) {
      CAPTURE(file);
      CAPTURE(hedge::BaselineName(s, b));
      const hedge::PolicyTree pt = hedge::BuildBaseline(s, b);
      CHECK(hedge::CheckReachable(s, pt.tree, pt.policy).empty());
      const int n = s.num_robots();
      REQUIRE(pt.policy.routes.size() == pt.tree.outcome_nodes().size() * n);
      for (std::size_t o = 0; o < pt.tree.outcome_nodes().size(); ++o) {
        const int id = pt.tree.outcome_nodes()[o];
        const hedge::BeliefNode& node = pt.tree.node(id);
        const hedge::DestinationSet open = pt.tree.OpenDestinations(id);
        hedge::DestinationSet used = 0;
        int routed = 0;
        for (int i = 0; i < n; ++i) {
          const int d = pt.policy.routes[o * n + i];
          if (!hedge::Contains(node.alive, i) || d < 0) continue;
          CHECK(hedge::Contains(open, d));
          CHECK_FALSE(hedge::Contains(used, d));
          used |= hedge::DestinationSet{1} << d;
          ++routed;
        }
        CHECK(routed == std::min(hedge::Count(node.alive), std::popcount(open)));
      }
    }
  }
}

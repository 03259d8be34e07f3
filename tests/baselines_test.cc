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

using hedge::test::BruteForceAssignment;
using hedge::test::LoadShipped;
using hedge::test::ShippedScenarios;

int Index(const hedge::Scenario& s, const std::string& robot) {
  for (int i = 0; i < s.num_robots(); ++i)
    if (s.robots[i].name == robot) return i;
  return -1;
}

}  // namespace

TEST_CASE("ParseBaseline: round-trips BaselineName and names what is wrong") {
  const hedge::Scenario s = LoadShipped("thesis_exp1.yaml");
  for (const char* text :
       {"reactive", "fixed", "committed:r1=d2", "committed:r2=d1", "toward:r1=d2"}) {
    const hedge::Baseline parsed = hedge::ParseBaseline(s, text);
    CHECK(hedge::BaselineName(s, parsed) == text);
    CHECK(parsed.deprecation.empty());
  }
  const hedge::Baseline committed = hedge::ParseBaseline(s, "committed:r2=d1");
  CHECK(committed.kind == hedge::BaselineKind::kCommitted);
  CHECK(committed.robot == 1);
  CHECK(committed.destination == 0);
  const hedge::Baseline toward = hedge::ParseBaseline(s, "toward:r2=d1");
  CHECK(toward.kind == hedge::BaselineKind::kToward);
  CHECK(toward.robot == 1);
  CHECK(toward.destination == 0);
  // The old name still works, says so, and means committed.
  const hedge::Baseline old = hedge::ParseBaseline(s, "straight:r2=d1");
  CHECK(old.kind == hedge::BaselineKind::kCommitted);
  CHECK(old.robot == 1);
  CHECK(hedge::BaselineName(s, old) == "committed:r2=d1");
  CHECK(old.deprecation.find("deprecated") != std::string::npos);
  CHECK(old.deprecation.find("committed") != std::string::npos);
  for (const char* kind : {"toward", "committed", "straight"}) {
    CAPTURE(kind);
    const std::string k(kind);
    CHECK_THROWS_WITH_AS(hedge::ParseBaseline(s, k + ":r9=d1"),
                         doctest::Contains("no robot named 'r9'"), std::invalid_argument);
    CHECK_THROWS_WITH_AS(hedge::ParseBaseline(s, k + ":r1=d7"),
                         doctest::Contains("no destination named 'd7'"), std::invalid_argument);
    CHECK_THROWS_WITH_AS(hedge::ParseBaseline(s, k), doctest::Contains("ROBOT=DESTINATION"),
                         std::invalid_argument);
    CHECK_THROWS_WITH_AS(hedge::ParseBaseline(s, k + ":r1"), doctest::Contains("ROBOT=DESTINATION"),
                         std::invalid_argument);
  }
  CHECK_THROWS_WITH_AS(hedge::ParseBaseline(s, "fixed:r1"), doctest::Contains("takes no argument"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(hedge::ParseBaseline(s, "greedy"),
                       doctest::Contains("unknown policy 'greedy'"), std::invalid_argument);
}

TEST_CASE("StandardBaselines: toward and committed for every pair only while the pairs are few") {
  const hedge::Scenario two = LoadShipped("thesis_exp1.yaml");
  CHECK(hedge::StandardBaselines(two).size() == 2 + 4 + 4);
  CHECK(hedge::StandardBaselines(two, 3).size() == 2);
}

TEST_CASE(
    "Thesis experiment 1: never-switch is equation (11) and the plan beats reactive and fixed") {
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
  square.destinations = {
      {"x", {1, 5}, 9.0}, {"y", {12, 3}, 14.0}, {"z", {6, 6}, 11.0}, {"w", {-4, 2}, 6.0}};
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

TEST_CASE("CommittedPolicy: the named robot heads for its destination at full speed throughout") {
  const hedge::Scenario s = LoadShipped("thesis_fig14.yaml");
  const int r1 = Index(s, "r1");
  const hedge::PolicyTree pt = hedge::BuildBaseline(s, hedge::ParseBaseline(s, "committed:r1=d1"));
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
      CHECK(hedge::IsDrivable(s, pt.tree, pt.policy, nullptr));
      const int n = s.num_robots();
      // Explicit routes (reactive, fixed, committed) or the model's leaf rules (toward): the
      // evaluator's breakdown says who goes where either way.
      const hedge::Evaluation evaluation = hedge::Evaluate(s, pt.tree, pt.policy);
      REQUIRE(evaluation.outcomes.size() == pt.tree.outcome_nodes().size());
      for (std::size_t o = 0; o < pt.tree.outcome_nodes().size(); ++o) {
        const int id = pt.tree.outcome_nodes()[o];
        const hedge::BeliefNode& node = pt.tree.node(id);
        const hedge::DestinationSet open = pt.tree.OpenDestinations(id);
        hedge::DestinationSet used = 0;
        int routed = 0;
        for (const hedge::Route& route : evaluation.outcomes[o].routes) {
          CHECK(hedge::Contains(node.alive, route.robot));
          CHECK(hedge::Contains(open, route.destination));
          CHECK_FALSE(hedge::Contains(used, route.destination));
          used |= hedge::DestinationSet{1} << route.destination;
          ++routed;
        }
        CHECK(routed == std::min(hedge::Count(node.alive), std::popcount(open)));
        if (!pt.policy.routes.empty()) {
          for (int i = 0; i < n; ++i) {
            if (!hedge::Contains(node.alive, i)) CHECK(pt.policy.routes[o * n + i] == -1);
          }
        }
      }
    }
  }
}

namespace {

// The point of the disc around `from` of radius `reach` nearest `target`, from the definition:
// along the line to the target, at most `reach` away.
Eigen::Vector2d NearestPointOfDisc(const Eigen::Vector2d& from, double reach,
                                   const Eigen::Vector2d& target) {
  const double distance = (target - from).norm();
  if (distance == 0.0) return target;
  return from + std::min(reach, distance) / distance * (target - from);
}

double ValueOf(const hedge::Scenario& s, const hedge::PolicyTree& pt) {
  return hedge::Evaluate(s, pt.tree, pt.policy).expected_reward;
}

// R heads toward D, every other robot toward its `heading`, waypoints only (no finishes): the
// straight-line policies the toward optimisation starts from.
hedge::PolicyTree TowardWithOthersStraight(const hedge::Scenario& s, int robot, int destination,
                                           const std::vector<int>& heading) {
  return hedge::BuildPolicy(
      s, {},
      [&](const hedge::BeliefTree& tree, const hedge::BeliefNode& node,
          const std::vector<Eigen::Vector2d>& positions, std::vector<hedge::Move>& moves) {
        for (int i = 0; i < s.num_robots(); ++i) {
          if (!hedge::Contains(node.alive, i)) continue;
          const int d = i == robot ? destination : heading[i];
          moves[i].waypoint = NearestPointOfDisc(
              positions[i], hedge::ReachRadius(s, tree, node.id, i), s.destinations[d].position);
        }
      });
}

}  // namespace

TEST_CASE("TowardPolicy: the named robot's waypoints are the points of its reach discs nearest D") {
  for (const char* file : {"thesis_exp2.yaml", "thesis_fig14.yaml", "three_robots.yaml"}) {
    const hedge::Scenario s = LoadShipped(file);
    for (int r = 0; r < s.num_robots(); ++r) {
      for (int d = 0; d < s.num_destinations(); ++d) {
        CAPTURE(file);
        CAPTURE(r);
        CAPTURE(d);
        const hedge::PolicyTree pt = hedge::TowardPolicy(s, r, d);
        CHECK(pt.policy.routes.empty());  // the leaves follow the model's rules
        CHECK(hedge::IsDrivable(s, pt.tree, pt.policy, nullptr));
        for (int id : pt.tree.decision_nodes()) {
          const hedge::BeliefNode& node = pt.tree.node(id);
          CHECK(node.finishing == 0);
          if (!hedge::Contains(node.alive, r)) continue;
          const Eigen::Vector2d want =
              NearestPointOfDisc(hedge::PositionAt(s, pt.tree, pt.policy, id, r),
                                 hedge::ReachRadius(s, pt.tree, id, r), s.destinations[d].position);
          CHECK((pt.policy.waypoint(node.decision_index, r) - want).norm() < 1e-9);
        }
      }
    }
  }
}

TEST_CASE(
    "TowardPolicy on thesis experiment 2: toward d2 is close to the plan, below it, above its "
    "starts") {
  const hedge::Scenario s = LoadShipped("thesis_exp2.yaml");
  const int r1 = Index(s, "r1"), r2 = Index(s, "r2");
  const hedge::Plan plan = hedge::Planner().Solve(s);
  const double optimum = plan.evaluation.expected_reward;
  const hedge::PolicyTree plan_tree{plan.tree, plan.policy};
  hedge::TowardOptions options;
  options.extra_start = &plan_tree;
  double toward_value[2] = {0.0, 0.0};
  for (int d = 0; d < 2; ++d) {
    CAPTURE(d);
    const hedge::PolicyTree toward = hedge::TowardPolicy(s, r1, d, {}, options);
    toward_value[d] = ValueOf(s, toward);
    // A restriction of the plan's choices cannot beat the plan.
    CHECK(toward_value[d] <= optimum + 1e-9);
    // At least as good as every start: r2 straight toward each destination...
    for (int e = 0; e < 2; ++e) {
      std::vector<int> heading(2, 0);
      heading[r2] = e;
      CHECK(toward_value[d] >= ValueOf(s, TowardWithOthersStraight(s, r1, d, heading)) - 1e-12);
    }
    // ... and r2 on the plan's waypoints (r2's discs depend on r2's waypoints only).
    hedge::PolicyTree from_plan = TowardWithOthersStraight(s, r1, d, {0, 0});
    REQUIRE(from_plan.tree.num_decision_nodes() == plan.tree.num_decision_nodes());
    for (int w = 0; w < plan.tree.num_decision_nodes(); ++w) {
      from_plan.policy.waypoint(w, r2) = plan.policy.waypoint(w, r2);
    }
    CHECK(toward_value[d] >= ValueOf(s, from_plan) - 1e-12);
  }
  // The thesis' Figure 8: heading toward d2 comes close to the optimum without reaching it
  // (r1's optimal path bends between the destinations), and beats heading toward d1.
  CHECK(toward_value[1] < optimum - 1e-6);
  CHECK(toward_value[1] > toward_value[0]);
  CHECK(toward_value[1] > optimum - 0.1 * std::abs(optimum));
  // Free to switch at the checkpoint, toward d2 beats committing to d2 (0.181 in docs/cli.md).
  CHECK(toward_value[1] > ValueOf(s, hedge::CommittedPolicy(s, r1, 1)) + 0.1);
}

TEST_CASE("TowardPolicy: the simulator agrees with the evaluator (z within 4)") {
  for (const char* file : {"thesis_exp3.yaml", "three_robots.yaml"}) {
    CAPTURE(file);
    const hedge::Scenario s = LoadShipped(file);
    const hedge::PolicyTree pt = hedge::TowardPolicy(s, 0, 1);
    const double exact = ValueOf(s, pt);
    hedge::Simulator::Options options;
    options.trials = 400'000;
    options.seed = 7;
    const hedge::SimulationSummary summary = hedge::Simulate(s, pt.tree, pt.policy, options);
    REQUIRE(summary.standard_error > 0.0);
    CHECK(std::abs(summary.mean - exact) / summary.standard_error < 4.0);
  }
}

TEST_CASE("TowardOptions: defaults are valid; nonsense is refused naming the field") {
  std::string why;
  CHECK(hedge::TowardOptions{}.IsValid(&why));
  hedge::TowardOptions bad;
  bad.max_starts = 0;
  CHECK_FALSE(bad.IsValid(&why));
  CHECK(why.find("max_starts = 0") != std::string::npos);
  const hedge::Scenario s = LoadShipped("thesis_exp1.yaml");
  CHECK_THROWS_WITH_AS(hedge::TowardPolicy(s, 0, 0, {}, bad), doctest::Contains("max_starts"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(hedge::TowardPolicy(s, 5, 0), doctest::Contains("robot = 5"),
                       std::invalid_argument);
}

namespace {

// Two robots on a line, nobody fails, one checkpoint at t = 1, c = 1, both rewards 20:
// psi(a, d1) = 20 - 21 = -1, psi(a, d2) = 20 - 31 = -11, psi(b, d1) = 20 - 4 = 16,
// psi(b, d2) = 20 - 6 = 14. The one-to-one rule takes a -> d1, b -> d2 (13 beats 5); with
// idling the best partial assignment is b -> d1 alone (16), which dropping the negative pair
// of the one-to-one assignment (14) would miss.
hedge::Scenario IdlingLine(bool may_idle) {
  hedge::Scenario s;
  s.name = "idling-line";
  s.checkpoints = {1.0};
  s.robots = {{.name = "a", .start = {-21, 0}}, {.name = "b", .start = {4, 0}}};
  s.destinations = {{.name = "d1", .position = {0, 0}, .reward = 20},
                    {.name = "d2", .position = {10, 0}, .reward = 20}};
  s.robots_may_idle = may_idle;
  return s;
}

// The destinations robot i completes with a positive chance, sorted, each once.
std::vector<int> Completed(const hedge::Evaluation& evaluation, int i) {
  std::vector<int> completed;
  for (const auto* outcomes : {&evaluation.outcomes, &evaluation.finishes}) {
    for (const hedge::Outcome& outcome : *outcomes) {
      for (const hedge::Route& route : outcome.routes) {
        if (route.robot == i && route.completion_probability > 0) {
          completed.push_back(route.destination);
        }
      }
    }
  }
  std::sort(completed.begin(), completed.end());
  completed.erase(std::unique(completed.begin(), completed.end()), completed.end());
  return completed;
}

}  // namespace

TEST_CASE("FixedPolicy with robots_may_idle: the initial assignment may leave a robot idle") {
  SUBCASE("the best partial assignment, not the one-to-one one with its negative pair dropped") {
    const hedge::PolicyTree idle = hedge::FixedPolicy(IdlingLine(true));
    const hedge::Evaluation with = hedge::Evaluate(IdlingLine(true), idle.tree, idle.policy);
    CHECK(with.expected_reward == doctest::Approx(16.0).epsilon(1e-12));
    CHECK(Completed(with, 0).empty());
    CHECK(Completed(with, 1) == std::vector<int>{0});
    // Without the option nothing changes: the thesis' one-to-one rule, 20 - 21 + 20 - 6.
    const hedge::PolicyTree strict = hedge::FixedPolicy(IdlingLine(false));
    const hedge::Evaluation without =
        hedge::Evaluate(IdlingLine(false), strict.tree, strict.policy);
    CHECK(without.expected_reward == doctest::Approx(13.0).epsilon(1e-12));
    CHECK(Completed(without, 0) == std::vector<int>{0});
    CHECK(Completed(without, 1) == std::vector<int>{1});
  }
  SUBCASE("speeds 10 and 0.1: the slow robot idles rather than earn 15 - 100 at d2") {
    // r1 reaches d2 at sqrt(200) / 10 = sqrt(2) and reports at tau_1 = 5 if alive (1/2); r2
    // idles, also as the lone survivor (d2 from its start at t = 5 pays 15 - 105).
    const hedge::Scenario idle_scenario = hedge::test::FastAndSlowThesisExp1(true);
    const hedge::PolicyTree idle = hedge::FixedPolicy(idle_scenario);
    const hedge::Evaluation with = hedge::Evaluate(idle_scenario, idle.tree, idle.policy);
    CHECK(with.expected_reward == doctest::Approx(0.5 * (15 - std::sqrt(2.0))).epsilon(1e-12));
    CHECK(Completed(with, 1).empty());
    // Without the option: from the starts r1 -> d1 (10 - sqrt(2)) and r2 -> d2 (15 - 100)
    // beat the swap; r1 finishes at sqrt(2) and counts if alive at tau_1 (1/2); r2 alive at
    // tau_1 (1/2) drives on to d2 (or, alone, chooses it again), arriving at t = 100 after the
    // last checkpoint: counted whatever happens later.
    const hedge::Scenario strict_scenario = hedge::test::FastAndSlowThesisExp1(false);
    const hedge::PolicyTree strict = hedge::FixedPolicy(strict_scenario);
    const hedge::Evaluation without = hedge::Evaluate(strict_scenario, strict.tree, strict.policy);
    CHECK(without.expected_reward ==
          doctest::Approx(0.5 * (10 - std::sqrt(2.0)) + 0.5 * (15 - 100)).epsilon(1e-12));
    CHECK(!Completed(without, 1).empty());
    for (int d : Completed(without, 1)) CHECK(d == 1);
  }
}

TEST_CASE(
    "TowardPolicy stopped before its first solve is its best start: the same policy as no "
    "iterations, termination cancelled or time_limit, no solve and no evaluation counted") {
  const hedge::Scenario s = LoadShipped("three_robots.yaml");
  // TowardOptions::max_starts' rule: 3 destinations ^ 2 other robots = 9 <= 16 combinations.
  const int starts = 9;
  hedge::TowardOptions no_iterations;
  no_iterations.max_iterations = 0;
  hedge::TowardSummary unstopped;
  const hedge::PolicyTree best_start = hedge::TowardPolicy(s, 0, 1, {}, no_iterations, &unstopped);
  CHECK(unstopped.termination == hedge::TowardTermination::kCompleted);
  CHECK(unstopped.num_starts == starts);
  CHECK(unstopped.num_solves == starts);

  hedge::CancellationToken token;
  token.Cancel();
  const hedge::StopCondition cancelled = hedge::StopCondition().WithToken(token);
  const hedge::StopCondition expired =
      hedge::StopCondition().WithDeadline(hedge::StopCondition::Clock::now());
  for (const auto& [stop, termination] :
       {std::pair{cancelled, hedge::TowardTermination::kCancelled},
        std::pair{expired, hedge::TowardTermination::kTimeLimit}}) {
    CAPTURE(hedge::ToString(termination));
    hedge::TowardOptions options;
    options.stop = stop;
    hedge::TowardSummary summary;
    const hedge::PolicyTree stopped = hedge::TowardPolicy(s, 0, 1, {}, options, &summary);
    CHECK(summary.termination == termination);
    CHECK(summary.num_starts == starts);
    CHECK(summary.num_solves == 0);
    CHECK(summary.num_evaluations == 0);
    CHECK(stopped.policy.waypoints == best_start.policy.waypoints);
    CHECK(summary.expected_reward == ValueOf(s, stopped));
  }
  // BuildBaseline hands its stop to the toward optimisation.
  const hedge::PolicyTree built =
      hedge::BuildBaseline(s, hedge::ParseBaseline(s, "toward:r1=centre"), {}, nullptr, cancelled);
  CHECK(built.policy.waypoints == best_start.policy.waypoints);

  // Unstopped, the solves improve on the best start (or keep it).
  hedge::TowardSummary full;
  const hedge::PolicyTree optimised = hedge::TowardPolicy(s, 0, 1, {}, {}, &full);
  CHECK(full.termination == hedge::TowardTermination::kCompleted);
  CHECK(full.num_solves == starts);
  CHECK(full.num_evaluations > 0);
  CHECK(ValueOf(s, optimised) >= ValueOf(s, best_start) - 1e-12);
}

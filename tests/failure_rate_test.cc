// Failure rates that change over time (docs/model.md, "Failure rates over time"): the one-piece
// case is the constant rate bit for bit, schedules give the hand-computed p_ij and one-robot
// rewards, the Monte Carlo agrees with the exact values, the remaining mission shifts the
// schedule, the files round-trip it, and every bad schedule is named.
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <doctest/doctest.h>

#include "hedge/baselines.h"
#include "hedge/bound.h"
#include "hedge/evaluate.h"
#include "hedge/io/json.h"
#include "hedge/io/scenario_file.h"
#include "hedge/mission.h"
#include "hedge/online_simulate.h"
#include "hedge/planner.h"
#include "hedge/simulate.h"
#include "hedge/sweep.h"
#include "test_support.h"

namespace {

using hedge::FailureRate;
using hedge::RatePiece;
using hedge::Scenario;

constexpr double kForever = std::numeric_limits<double>::infinity();

FailureRate TwoPieces() { return FailureRate({{20.0, 0.01}, {kForever, 0.05}}); }

// The problems of the scenario text with robot r1's failure_rate replaced by `rate` (YAML).
std::string ProblemsWithRate(const std::string& rate) {
  const std::string text =
      "checkpoints: [10, 30]\nrobots:\n  - {name: r1, start: [0, 0], failure_rate: " + rate +
      "}\ndestinations:\n  - {name: d1, position: [5, 0], reward: 10}\n";
  try {
    hedge::ParseScenario(text);
  } catch (const hedge::ScenarioError& e) {
    return e.what();
  }
  return "";
}

// The simulated mean is within 4 standard errors of the exact value (a test that fails by
// chance about once in 16,000 runs with a fixed seed: never, once it passes).
void CheckSimulatesTo(const Scenario& s, const hedge::BeliefTree& tree, const hedge::Policy& policy,
                      double exact) {
  hedge::Simulator::Options options;
  options.trials = 200000;
  options.seed = 5;
  options.num_threads = 2;
  const auto summary = hedge::Simulator(s, tree, policy).Run(options);
  CAPTURE(summary.mean);
  CAPTURE(summary.standard_error);
  CHECK(std::abs(summary.mean - exact) <= 4.0 * summary.standard_error);
}

}  // namespace

TEST_CASE("FailureRate: a constant rate is the one-piece schedule, bit for bit") {
  for (double rate : {0.0, 1e-9, std::log(2.0) / 5.0, 0.3, 7.0}) {
    const FailureRate r = rate;
    CHECK(r.IsConstant());
    CHECK(r.rate() == rate);
    for (auto [a, b] :
         {std::pair{0.0, 5.0}, std::pair{3.0, 6.0}, std::pair{2.0, 2.0}, std::pair{4.8, 6.0}}) {
      CHECK(r.Hazard(a, b) == rate * (b - a));
      CHECK(r.Survival(a, b) == std::exp(-rate * (b - a)));
    }
    if (rate > 0.0) {
      for (double h : {1e-6, 0.5, 3.0}) CHECK(r.TimeAtHazard(h) == h / rate);
    } else {
      CHECK(r.TimeAtHazard(0.5) == kForever);
    }
    CHECK(r.From(3.0) == r);
  }
  CHECK_THROWS_AS(TwoPieces().rate(), std::logic_error);
}

TEST_CASE("FailureRate: a schedule's hazard, survival, inverse and shift by hand") {
  const FailureRate r = TwoPieces();  // 0.01 on (0, 20], 0.05 after
  CHECK(r.At(5.0) == 0.01);
  CHECK(r.At(20.0) == 0.01);
  CHECK(r.At(25.0) == 0.05);
  CHECK(r.Hazard(0.0, 10.0) == doctest::Approx(0.1).epsilon(1e-15));
  CHECK(r.Hazard(10.0, 30.0) == doctest::Approx(0.01 * 10 + 0.05 * 10).epsilon(1e-15));
  CHECK(r.Hazard(25.0, 40.0) == doctest::Approx(0.05 * 15).epsilon(1e-15));
  CHECK(r.Survival(10.0, 30.0) == doctest::Approx(std::exp(-0.6)).epsilon(1e-15));
  // Lambda(t) = 0.01 t up to 20 (0.2), then 0.2 + 0.05 (t - 20).
  CHECK(r.TimeAtHazard(0.1) == doctest::Approx(10.0).epsilon(1e-14));
  CHECK(r.TimeAtHazard(0.2) == doctest::Approx(20.0).epsilon(1e-14));
  CHECK(r.TimeAtHazard(0.7) == doctest::Approx(30.0).epsilon(1e-14));
  // A zero-rate tail: the hazard stops at 0.2, so larger hazards are never reached.
  const FailureRate stops({{20.0, 0.01}, {kForever, 0.0}});
  CHECK(stops.TimeAtHazard(0.3) == kForever);
  // From t = 10: 0.01 for 10 more, then 0.05; from t = 25: just 0.05.
  CHECK(r.From(10.0) == FailureRate({{10.0, 0.01}, {kForever, 0.05}}));
  CHECK(r.From(25.0) == FailureRate(0.05));
  CHECK(r.From(20.0) == FailureRate(0.05));
  CHECK(hedge::ToString(r) == "0.01 until 20, then 0.05");
}

TEST_CASE("Scenario::SurvivalProbability: p_ij is exp(-integral of the rate over the interval)") {
  Scenario s;
  s.checkpoints = {10.0, 30.0, 40.0};
  s.robots = {{"r1", {0.0, 0.0}, 1.0, TwoPieces()},
              {"r2", {1.0, 0.0}, 1.0, FailureRate({{10.0, 0.0}, {30.0, 0.2}, {kForever, 0.0}})}};
  s.destinations = {{"d1", {5.0, 0.0}, 10.0}};
  REQUIRE(s.IsValid(nullptr));
  // By hand: r1 0.01 * 10; 0.01 * 10 + 0.05 * 10; 0.05 * 10.
  CHECK(s.SurvivalProbability(0, 0, 1) == doctest::Approx(std::exp(-0.1)).epsilon(1e-15));
  CHECK(s.SurvivalProbability(0, 1, 2) == doctest::Approx(std::exp(-0.6)).epsilon(1e-15));
  CHECK(s.SurvivalProbability(0, 2, 3) == doctest::Approx(std::exp(-0.5)).epsilon(1e-15));
  CHECK(s.SurvivalProbability(0, 0, 3) == doctest::Approx(std::exp(-1.2)).epsilon(1e-15));
  // r2 fails only in (10, 30], at 0.2: 4 units of hazard there, none elsewhere.
  CHECK(s.SurvivalProbability(1, 0, 1) == 1.0);
  CHECK(s.SurvivalProbability(1, 1, 2) == doctest::Approx(std::exp(-4.0)).epsilon(1e-15));
  CHECK(s.SurvivalProbability(1, 2, 3) == 1.0);
  // The belief tree's nodes carry the product: both alive at tau_2.
  const hedge::BeliefTree tree = hedge::BeliefTree::Build(s);
  bool found = false;
  for (const hedge::BeliefNode& node : tree.nodes()) {
    if (node.checkpoint == 2 && node.alive == 3u) {
      CHECK(node.probability == doctest::Approx(std::exp(-0.7) * std::exp(-4.0)).epsilon(1e-14));
      found = true;
    }
  }
  CHECK(found);
}

TEST_CASE("Planner: a one-robot mission's expected reward is its closed form under a schedule") {
  // One robot at the origin, speed 1, c = 1; checkpoints 10, 30, 40. d_far at 25 (reward 100)
  // arrives at 25 and reports at tau_2 = 30: (100 - 25) exp(-Lambda(30)); d_near at 5
  // (reward 60) reports at tau_1 = 10: (60 - 5) exp(-Lambda(10)). The lone survivor takes the
  // larger (docs/model.md, "Lone survivor").
  Scenario s;
  s.checkpoints = {10.0, 30.0, 40.0};
  s.destinations = {{"far", {25.0, 0.0}, 100.0}, {"near", {5.0, 0.0}, 60.0}};
  struct Case {
    FailureRate rate;
    double far, near;
  };
  const Case cases[] = {
      // Lambda(10) = 0.1, Lambda(30) = 0.2 + 0.5 = 0.7: near wins (49.8 > 37.2).
      {TwoPieces(), 75.0 * std::exp(-0.7), 55.0 * std::exp(-0.1)},
      // Rough ground first: Lambda(10) = Lambda(30) = 2: far wins (10.2 > 7.4).
      {FailureRate({{10.0, 0.2}, {kForever, 0.0}}), 75.0 * std::exp(-2.0), 55.0 * std::exp(-2.0)},
  };
  for (const Case& c : cases) {
    CAPTURE(hedge::ToString(c.rate));
    s.robots = {{"r1", {0.0, 0.0}, 1.0, c.rate}};
    const hedge::Plan plan = hedge::Planner().Solve(s);
    CHECK(plan.evaluation.expected_reward ==
          doctest::Approx(std::max(c.far, c.near)).epsilon(1e-12));
    REQUIRE(plan.evaluation.outcomes.size() == 1);
    REQUIRE(plan.evaluation.outcomes[0].routes.size() == 1);
    CHECK(plan.evaluation.outcomes[0].routes[0].destination == (c.far > c.near ? 0 : 1));
    CheckSimulatesTo(s, plan.tree, plan.policy, plan.evaluation.expected_reward);
  }
}

TEST_CASE("Simulator: plans and baselines under schedules simulate to their exact values") {
  std::vector<Scenario> scenarios = {hedge::test::LoadShipped("wear_out.yaml")};
  // Three robots on a random mission with a schedule each (their pieces cross checkpoints).
  std::mt19937 rng(2026);
  Scenario random = hedge::test::RandomScenarioWithRate(rng, 3, 3, 3, 0.1);
  std::uniform_real_distribution<double> rate(0.0, 0.4);
  for (hedge::Robot& r : random.robots) {
    const double tau_k = random.checkpoints.back();
    r.failure_rate =
        FailureRate({{0.3 * tau_k, rate(rng)}, {0.8 * tau_k, rate(rng)}, {kForever, rate(rng)}});
  }
  scenarios.push_back(random);
  for (const Scenario& s : scenarios) {
    CAPTURE(hedge::test::Describe(s));
    const hedge::Plan plan = hedge::Planner().Solve(s);
    CheckSimulatesTo(s, plan.tree, plan.policy, plan.evaluation.expected_reward);
    for (const hedge::PolicyTree& baseline : {hedge::ReactivePolicy(s), hedge::FixedPolicy(s)}) {
      CheckSimulatesTo(s, baseline.tree, baseline.policy,
                       hedge::Evaluate(s, baseline.tree, baseline.policy).expected_reward);
    }
    // The online simulator of the plan's policy sees the same failures: the same mean.
    const hedge::PlanPolicy lookup(s, plan.tree, plan.policy);
    hedge::Simulator::Options options;
    options.trials = 20000;
    options.seed = 3;
    options.num_threads = 1;
    const double online = hedge::OnlineSimulator(s, lookup).Run(options).mean;
    const double offline = hedge::Simulator(s, plan.tree, plan.policy).Run(options).mean;
    CHECK(online == doctest::Approx(offline).epsilon(1e-12));
    // No checkpoint policy beats the clairvoyant bound.
    CHECK(hedge::UpperBound(s).value >= plan.evaluation.expected_reward - 1e-9);
  }
}

TEST_CASE("Simulator::FailureTimes: sampled by inverting the cumulative hazard") {
  // P(T <= t) = 1 - exp(-Lambda(t)); nobody fails after tau_k = 40.
  Scenario s;
  s.checkpoints = {10.0, 30.0, 40.0};
  s.robots = {{"r1", {0.0, 0.0}, 1.0, TwoPieces()}, {"r2", {0.0, 1.0}, 1.0, 0.02}};
  s.destinations = {{"d1", {5.0, 0.0}, 10.0}, {"d2", {5.0, 1.0}, 10.0}};
  const hedge::PolicyTree pt = hedge::ReactivePolicy(s);
  const hedge::Simulator simulator(s, pt.tree, pt.policy);
  constexpr int kTrials = 40000;
  const double times[] = {5.0, 20.0, 35.0, 40.0};
  int below[4] = {0, 0, 0, 0};
  int later = 0;
  for (int t = 0; t < kTrials; ++t) {
    const double failure = simulator.FailureTimes(9, t)[0];
    if (std::isfinite(failure) && failure > 40.0) ++later;
    for (int c = 0; c < 4; ++c) below[c] += failure <= times[c];
  }
  CHECK(later == 0);
  const double hazard[] = {0.05, 0.2, 0.2 + 0.05 * 15, 0.2 + 0.05 * 20};
  for (int c = 0; c < 4; ++c) {
    CAPTURE(times[c]);
    const double p = 1.0 - std::exp(-hazard[c]);
    const double se = std::sqrt(p * (1 - p) / kTrials);
    CHECK(std::abs(below[c] / double(kTrials) - p) <= 4.0 * se);
  }
}

TEST_CASE("Remaining: a schedule in absolute time is shifted by tau_j") {
  const Scenario s = hedge::test::LoadShipped("wear_out.yaml");
  hedge::MissionState state;
  state.checkpoint = 1;  // tau_1 = 2
  state.alive = {0, 1};
  state.positions = {s.robots[0].start, s.robots[1].start};
  const hedge::RemainingMission rest = hedge::Remaining(s, state);
  REQUIRE(rest.scenario.num_checkpoints() == s.num_checkpoints() - 1);
  for (int i = 0; i < 2; ++i) {
    for (int a = 0; a < rest.scenario.num_checkpoints(); ++a) {
      for (int b = a; b <= rest.scenario.num_checkpoints(); ++b) {
        CHECK(rest.scenario.SurvivalProbability(i, a, b) ==
              doctest::Approx(hedge::test::IntervalSurvival(s.robots[i].failure_rate,
                                                            s.CheckpointTime(1 + a),
                                                            s.CheckpointTime(1 + b)))
                  .epsilon(1e-14));
      }
    }
  }
  // r1's rough ground ended at t = 2: from tau_1 on it has the road's rate only.
  CHECK(rest.scenario.robots[0].failure_rate == FailureRate(0.02));
  CHECK(rest.scenario.robots[1].failure_rate ==
        FailureRate({{1.0, 0.01}, {3.0, 0.1}, {kForever, 0.3}}));
}

TEST_CASE("Plan JSON: a schedule is written as its pieces and read back, a constant as a number") {
  const Scenario s = hedge::test::LoadShipped("wear_out.yaml");
  const hedge::Plan plan = hedge::Planner().Solve(s);
  const nlohmann::json j = hedge::ToJson(plan);
  const nlohmann::json& rate = j.at("input").at("robots").at(1).at("failure_rate");
  REQUIRE(rate.is_array());
  CHECK(rate.size() == 3);
  CHECK(rate[0].at("until") == 3.0);
  CHECK(rate[0].at("rate") == 0.01);
  CHECK_FALSE(rate[2].contains("until"));
  const hedge::Plan back = hedge::ReadPlanJson(j);
  for (int i = 0; i < 2; ++i)
    CHECK(back.scenario.robots[i].failure_rate == s.robots[i].failure_rate);
  CHECK(back.evaluation.expected_reward == plan.evaluation.expected_reward);
  const hedge::Plan constant = hedge::Planner().Solve(hedge::test::LoadShipped("thesis_exp1.yaml"));
  CHECK(hedge::ToJson(constant).at("input").at("robots").at(0).at("failure_rate").is_number());
}

TEST_CASE("Scenario files: every bad schedule is named with its path and value") {
  CHECK(ProblemsWithRate("[{until: 20, rate: 0.01}, {rate: 0.05}]").empty());
  CHECK(ProblemsWithRate("[{rate: 0.05}]").empty());
  CHECK(ProblemsWithRate("[]") ==
        "robots[0].failure_rate = []: the schedule must not be empty (give a number, or pieces "
        "{until, rate} ending with {rate})");
  CHECK(ProblemsWithRate("[{until: 20, rate: 0.01}, {until: 10, rate: 0.02}, {rate: 0.05}]") ==
        "robots[0].failure_rate[1].until = 10: must be greater than "
        "robots[0].failure_rate[0].until = 20");
  CHECK(ProblemsWithRate("[{until: 0, rate: 0.01}, {rate: 0.05}]") ==
        "robots[0].failure_rate[0].until = 0: must be > 0");
  CHECK(ProblemsWithRate("[{until: -3, rate: 0.01}, {rate: 0.05}]") ==
        "robots[0].failure_rate[0].until = -3: must be > 0");
  CHECK(ProblemsWithRate("[{until: 20, rate: -0.01}, {rate: 0.05}]") ==
        "robots[0].failure_rate[0].rate = -0.01: must be >= 0");
  CHECK(ProblemsWithRate("[{until: 20, rate: .nan}, {rate: 0.05}]") ==
        "robots[0].failure_rate[0].rate = nan: must be finite");
  CHECK(ProblemsWithRate("[{until: 20}, {rate: 0.05}]") ==
        "robots[0].failure_rate[0].rate: missing");
  CHECK(ProblemsWithRate("[{rate: 0.01}, {rate: 0.05}]") ==
        "robots[0].failure_rate[0].until: missing (only the last piece runs to the end of the "
        "mission)");
  CHECK(ProblemsWithRate("[{until: 20, rate: 0.01}, {until: 30, rate: 0.05}]") ==
        "robots[0].failure_rate[1].until = 30: the last piece runs to the end of the mission and "
        "has no until (add a piece after it)");
  CHECK(ProblemsWithRate("[{until: 20, rat: 0.01}, {rate: 0.05}]") ==
        "robots[0].failure_rate[0].rat: unknown key (did you mean 'rate'?)\n"
        "robots[0].failure_rate[0].rate: missing");
  CHECK(ProblemsWithRate("[0.01, {rate: 0.05}]") ==
        "robots[0].failure_rate[0] = 0.01: must be a map {until: t, rate: a}");
  CHECK(ProblemsWithRate("{rate: 0.05}") ==
        "robots[0].failure_rate = {rate: 0.05}: must be a number or a list of pieces "
        "[{until: t, rate: a}, ..., {rate: a}]");
  // The library's own check, for schedules built in code.
  Scenario s = hedge::test::LoadShipped("thesis_exp1.yaml");
  s.robots[1].failure_rate = FailureRate(std::vector<RatePiece>{});
  std::string why;
  CHECK_FALSE(s.IsValid(&why));
  CHECK(why.starts_with("robots[1].failure_rate = []: the schedule must not be empty"));
  CHECK_THROWS_AS(hedge::Planner().Solve(s), hedge::ScenarioError);
}

TEST_CASE("ApplySweepValue: a sweep over a robot's rate replaces its schedule by a constant") {
  // docs/cli.md: "failure_rate" and "survival" sweeps set a constant rate.
  const Scenario s = hedge::test::LoadShipped("wear_out.yaml");
  hedge::SweepSpec spec;
  spec.parameter = hedge::SweepParameter::kFailureRate;
  spec.target = "r2";
  spec.range = {0.0, 0.5};
  const Scenario swept = hedge::ApplySweepValue(s, spec, 0.25);
  CHECK(swept.robots[1].failure_rate == FailureRate(0.25));
  CHECK(swept.robots[0].failure_rate == s.robots[0].failure_rate);
}

#include "hedge/simulate.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <doctest/doctest.h>

#include "hedge/baselines.h"
#include "hedge/evaluate.h"
#include "hedge/planner.h"
#include "hedge/policy.h"

#include "test_support.h"

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

using hedge::test::LoadShipped;
using hedge::test::ShippedScenarios;

// Planning is the slow part; each scenario is planned once per test run.
const hedge::Plan& PlanOf(const std::string& file) {
  static std::map<std::string, hedge::Plan> plans;
  auto it = plans.find(file);
  if (it == plans.end()) it = plans.emplace(file, hedge::Planner().Solve(LoadShipped(file))).first;
  return it->second;
}

hedge::Simulator::Options Trials(std::int64_t trials, std::uint64_t seed = 7, int threads = 2) {
  hedge::Simulator::Options options;
  options.trials = trials;
  options.seed = seed;
  options.num_threads = threads;
  return options;
}

// One robot, one destination 3 away (reward 10), checkpoints (5, 10), rate 0.1.
hedge::Scenario LoneEarlyFinisher() {
  hedge::Scenario s;
  s.checkpoints = {5.0, 10.0};
  s.robots = {{"r1", {0.0, 0.0}, 1.0, 0.1}};
  s.destinations = {{"d1", {3.0, 0.0}, 10.0}};
  return s;
}

}  // namespace

TEST_CASE("Simulator::Options: the defaults are valid and bad values are named") {
  std::string why;
  CHECK(hedge::Simulator::Options{}.IsValid(&why));
  hedge::Simulator::Options options;
  options.trials = 0;
  CHECK_FALSE(options.IsValid(&why));
  CHECK(why.find("trials = 0") != std::string::npos);
  options = {};
  options.num_threads = -3;
  CHECK_FALSE(options.IsValid(&why));
  CHECK(why.find("threads = -3") != std::string::npos);
  options = {};
  options.max_seconds = -1.0;
  CHECK_FALSE(options.IsValid(&why));
  CHECK(why.find("max_seconds = -1") != std::string::npos);
  options = {};
  options.running_average_points = -1;
  CHECK_FALSE(options.IsValid(&why));
  CHECK(why.find("running_average_points = -1") != std::string::npos);

  const hedge::Scenario s = LoneEarlyFinisher();
  const hedge::PolicyTree pt = hedge::ReactivePolicy(s);
  const hedge::Simulator simulator(s, pt.tree, pt.policy);
  options.running_average_points = 10;
  options.trials = hedge::Simulator::kMaxTrials + 1;
  CHECK_THROWS_WITH_AS(simulator.Run(options), doctest::Contains("trials = 1000000000001"),
                       std::invalid_argument);
}

TEST_CASE("SimulationTermination: ToString names each value distinctly, as the JSON spells it") {
  CHECK(hedge::ToString(hedge::SimulationTermination::kCompleted) == "completed");
  CHECK(hedge::ToString(hedge::SimulationTermination::kTimeLimit) == "time_limit");
  CHECK(hedge::ToString(hedge::SimulationTermination::kCancelled) == "cancelled");
}

TEST_CASE("Simulator: a lone robot finishing early counts iff it survives to report at tau_1") {
  const hedge::Scenario s = LoneEarlyFinisher();
  const hedge::PolicyTree pt = hedge::ReactivePolicy(s);  // no decision node: the leaf rule
  hedge::Policy model_rules = pt.policy;
  model_rules.routes.clear();
  const hedge::Simulator simulator(s, pt.tree, model_rules);
  // Arrives at 3, reports at tau_1 = 5.
  CHECK(simulator.Reward(std::vector<double>{4.0}) == 0.0);
  CHECK(simulator.Reward(std::vector<double>{5.5}) == doctest::Approx(7.0));
  CHECK(simulator.Reward(std::vector<double>{kInf}) == doctest::Approx(7.0));
  const hedge::SimulationSummary summary = simulator.Run(Trials(1'000'000));
  const double expected = std::exp(-0.5) * 7.0;
  // A Bernoulli(p) times 7: se = 7 sqrt(p (1 - p) / N).
  const double p = std::exp(-0.5);
  CHECK(summary.standard_error ==
        doctest::Approx(7.0 * std::sqrt(p * (1 - p) / 1e6)).epsilon(0.01));
  CHECK(std::abs(summary.mean - expected) < 4.0 * summary.standard_error);
  CHECK(summary.termination == hedge::SimulationTermination::kCompleted);
  CHECK(summary.trials == 1'000'000);
}

TEST_CASE("Simulator: a lone survivor weighs each destination by its chance to report") {
  hedge::Scenario s = LoneEarlyFinisher();
  // d2 pays 14 - 6 = 8 > 7 but reports at tau_2 = 10: exp(-1) * 8 = 2.94 < exp(-0.5) * 7 = 4.25.
  s.destinations.push_back({"d2", {-6.0, 0.0}, 14.0});
  const hedge::BeliefTree tree = hedge::BeliefTree::Build(s);
  hedge::Policy policy;
  policy.num_robots = 1;
  const hedge::Simulator simulator(s, tree, policy);
  CHECK(simulator.Reward(std::vector<double>{kInf}) == doctest::Approx(7.0));
  CHECK(simulator.Reward(std::vector<double>{7.0}) == doctest::Approx(7.0));
  const hedge::SimulationSummary summary = simulator.Run(Trials(200'000));
  CHECK(std::abs(summary.mean - std::exp(-0.5) * 7.0) < 4.0 * summary.standard_error);
}

TEST_CASE("Simulator: a finisher that dies before reporting leaves its destination to another") {
  const hedge::Scenario s = hedge::test::FinisherAndBackup();
  const hedge::PolicyTree pt = hedge::test::HeadForD1(s);
  REQUIRE(pt.tree.FinishDestination(0, 0) == 0);
  REQUIRE(pt.tree.FinishDestination(0, 1) == -1);
  const hedge::Simulator simulator(s, pt.tree, pt.policy);
  const double backup = 10.0 - std::sqrt(73.0);  // r2 arrives at sqrt(73) < tau_2
  // r1 finishes at 3 and dies at 4, before its report at 5: r2 completes d1 instead.
  CHECK(simulator.Reward(std::vector<double>{4.0, kInf}) == doctest::Approx(backup));
  // ... but only if r2 is alive at its own report, tau_2 = 10.
  CHECK(simulator.Reward(std::vector<double>{4.0, 9.0}) == 0.0);
  CHECK(simulator.Reward(std::vector<double>{4.0, 10.5}) == doctest::Approx(backup));
  // r1 reports: d1 is closed and r2 earns nothing, whenever it fails.
  CHECK(simulator.Reward(std::vector<double>{6.0, kInf}) == doctest::Approx(7.0));
  CHECK(simulator.Reward(std::vector<double>{6.0, 2.0}) == doctest::Approx(7.0));
  CHECK(simulator.Reward(std::vector<double>{1.0, 2.0}) == 0.0);

  const double p1 = std::exp(-0.1 * 5.0), q2 = std::exp(-0.05 * 10.0);
  const double expected = p1 * 7.0 + (1.0 - p1) * q2 * backup;
  const hedge::SimulationSummary summary = simulator.Run(Trials(1'000'000));
  CHECK(std::abs(summary.mean - expected) < 4.0 * summary.standard_error);
  CHECK(hedge::Evaluate(s, pt.tree, pt.policy).expected_reward ==
        doctest::Approx(expected).epsilon(1e-12));
}

TEST_CASE("Simulator: a trial's reward is the walk of its own failure times") {
  const hedge::Plan& plan = PlanOf("thesis_fig14.yaml");
  const hedge::Simulator simulator(plan.scenario, plan.tree, plan.policy);
  const double last = plan.scenario.checkpoints.back();
  int failures = 0;
  for (std::int64_t t = 0; t < 2000; ++t) {
    const std::vector<double> times = simulator.FailureTimes(11, t);
    for (double time : times) {
      CHECK((std::isinf(time) || (time > 0.0 && time <= last)));
      failures += std::isinf(time) ? 0 : 1;
    }
    CHECK(simulator.Reward(times) == simulator.Trial(11, t));
  }
  // P(fail by tau_k) is 0.5 and 0.7: about 2400 of 4000.
  CHECK(failures > 2200);
  CHECK(failures < 2600);
}

TEST_CASE("Simulator: the same seed gives identical results with 1 and 2 threads") {
  const hedge::Plan& plan = PlanOf("thesis_fig14.yaml");
  const hedge::Simulator simulator(plan.scenario, plan.tree, plan.policy);
  // Not a multiple of the block size, so the last block is partial.
  const hedge::SimulationSummary one = simulator.Run(Trials(300'001, 42, 1));
  const hedge::SimulationSummary two = simulator.Run(Trials(300'001, 42, 2));
  CHECK(one.num_threads == 1);
  CHECK(two.num_threads == 2);
  CHECK(one.mean == two.mean);
  CHECK(one.standard_error == two.standard_error);
  CHECK(one.ci95 == two.ci95);
  REQUIRE(one.running_average.size() == two.running_average.size());
  for (std::size_t q = 0; q < one.running_average.size(); ++q) {
    CHECK(one.running_average[q].trial == two.running_average[q].trial);
    CHECK(one.running_average[q].mean == two.running_average[q].mean);
  }
  const hedge::SimulationSummary other = simulator.Run(Trials(300'001, 43, 2));
  CHECK(other.mean != one.mean);
  // The mean is the plain average of the trials.
  double sum = 0.0;
  for (std::int64_t t = 0; t < 300'001; ++t) sum += simulator.Trial(42, t);
  CHECK(one.mean == doctest::Approx(sum / 300'001).epsilon(1e-12));
}

TEST_CASE(
    "Simulator: the running average is log-spaced, exact at every point, and ends at the mean") {
  const hedge::Plan& plan = PlanOf("thesis_exp1.yaml");
  const hedge::Simulator simulator(plan.scenario, plan.tree, plan.policy);
  const std::int64_t trials = 50'000;
  hedge::Simulator::Options options = Trials(trials, 5);
  options.running_average_points = 40;
  const hedge::SimulationSummary summary = simulator.Run(options);
  const auto& points = summary.running_average;
  // Exactly the points asked for (issue 21: 100 asked gave 89).
  REQUIRE(points.size() == 40);
  CHECK(points.front().trial == 1);
  CHECK(points.back().trial == trials);
  CHECK(points.back().mean == summary.mean);
  const double step = std::log(static_cast<double>(trials)) / 39.0;  // log-spacing of the points
  std::vector<double> prefix(trials + 1, 0.0);
  for (std::int64_t t = 0; t < trials; ++t) prefix[t + 1] = prefix[t] + simulator.Trial(5, t);
  for (std::size_t q = 0; q < points.size(); ++q) {
    CAPTURE(points[q].trial);
    CHECK(points[q].mean ==
          doctest::Approx(prefix[points[q].trial] / points[q].trial).epsilon(1e-9));
    if (q == 0) continue;
    CHECK(points[q].trial > points[q - 1].trial);
    // Past the first integers, consecutive points are one log step apart (up to rounding).
    if (points[q - 1].trial >= 100) {
      const double gap = std::log(static_cast<double>(points[q].trial) / points[q - 1].trial);
      CHECK(gap == doctest::Approx(step).epsilon(0.05));
    }
  }
  options.running_average_points = 0;
  CHECK(simulator.Run(options).running_average.empty());
  // 100 asked of 2,000 trials: 100; of 30 trials: every trial once.
  options = Trials(2'000, 5);
  options.running_average_points = 100;
  CHECK(simulator.Run(options).running_average.size() == 100);
  options = Trials(30, 5);
  options.running_average_points = 100;
  const auto all = simulator.Run(options).running_average;
  REQUIRE(all.size() == 30);
  for (std::size_t q = 0; q < all.size(); ++q)
    CHECK(all[q].trial == static_cast<std::int64_t>(q + 1));
}

TEST_CASE(
    "Simulator: a cancelled or timed-out run reports the trials it ran, a deterministic prefix") {
  const hedge::Plan& plan = PlanOf("thesis_exp1.yaml");
  const hedge::Simulator simulator(plan.scenario, plan.tree, plan.policy);
  hedge::Simulator::Options options = Trials(1'000'000'000, 3);
  int calls = 0;
  options.progress = [&](std::int64_t done, std::int64_t total) {
    CHECK(done <= total);
    return ++calls < 2;
  };
  const hedge::SimulationSummary cancelled = simulator.Run(options);
  CHECK(calls == 2);
  CHECK(cancelled.termination == hedge::SimulationTermination::kCancelled);
  CHECK(cancelled.trials > 0);
  CHECK(cancelled.trials < cancelled.requested_trials);
  CHECK(cancelled.running_average.back().trial == cancelled.trials);
  CHECK(cancelled.running_average.back().mean == cancelled.mean);
  // The same trials, run to completion, give the same mean.
  const hedge::SimulationSummary again = simulator.Run(Trials(cancelled.trials, 3));
  CHECK(again.mean == doctest::Approx(cancelled.mean).epsilon(1e-12));

  options.progress = {};
  options.max_seconds = 0.05;
  const hedge::SimulationSummary timed = simulator.Run(options);
  CHECK(timed.termination == hedge::SimulationTermination::kTimeLimit);
  CHECK(timed.trials < timed.requested_trials);
  CHECK(timed.message.find("time limit") != std::string::npos);
}

TEST_CASE(
    "Simulator: an exception from the progress callback stops the run and reaches the caller") {
  const hedge::Plan& plan = PlanOf("thesis_exp1.yaml");
  const hedge::Simulator simulator(plan.scenario, plan.tree, plan.policy);
  hedge::Simulator::Options options = Trials(1'000'000'000, 3);
  options.progress = [](std::int64_t, std::int64_t) -> bool {
    throw std::runtime_error("interrupted");
  };
  CHECK_THROWS_WITH_AS(simulator.Run(options), "interrupted", std::runtime_error);
}

TEST_CASE("Simulator: refuses a policy that does not fit the tree or cannot be driven") {
  const hedge::Plan& plan = PlanOf("thesis_exp1.yaml");
  hedge::Policy policy = plan.policy;
  policy.waypoints.pop_back();
  CHECK_THROWS_WITH_AS(hedge::Simulator(plan.scenario, plan.tree, policy),
                       doctest::Contains("waypoints"), std::invalid_argument);
  policy = plan.policy;
  policy.waypoint(0, 0) += Eigen::Vector2d(100.0, 0.0);
  CHECK_THROWS_WITH_AS(hedge::Simulator(plan.scenario, plan.tree, policy),
                       doctest::Contains("cannot be driven"), std::invalid_argument);
  policy = plan.policy;
  policy.routes.assign(plan.tree.outcome_nodes().size() * 2, 0);  // both robots to d1
  CHECK_THROWS_WITH_AS(hedge::Simulator(plan.scenario, plan.tree, policy),
                       doctest::Contains("policy.routes"), std::invalid_argument);
  hedge::Scenario other = plan.scenario;
  other.robots.pop_back();
  CHECK_THROWS_WITH_AS(hedge::Simulator(other, plan.tree, plan.policy),
                       doctest::Contains("the tree has 2 robots"), std::invalid_argument);
}

TEST_CASE(
    "Shipped scenarios: every policy's simulated mean is within 4 standard errors of Evaluate") {
  for (const std::string& file : ShippedScenarios()) {
    const hedge::Plan& plan = PlanOf(file);
    const hedge::Scenario& s = plan.scenario;
    std::vector<std::pair<std::string, hedge::PolicyTree>> policies;
    policies.emplace_back("plan", hedge::PolicyTree{plan.tree, plan.policy});
    for (const hedge::Baseline& b : hedge::StandardBaselines(s)) {
      policies.emplace_back(hedge::BaselineName(s, b), hedge::BuildBaseline(s, b));
    }
    for (const auto& [name, pt] : policies) {
      CAPTURE(file);
      CAPTURE(name);
      const double exact = hedge::Evaluate(s, pt.tree, pt.policy).expected_reward;
      const hedge::SimulationSummary summary =
          hedge::Simulate(s, pt.tree, pt.policy, Trials(1'000'000, 2024));
      CAPTURE(summary.mean);
      CAPTURE(exact);
      CAPTURE(summary.standard_error);
      // A policy whose reward never varies (nobody can fail) must match to rounding.
      CHECK(std::abs(summary.mean - exact) <=
            4.0 * summary.standard_error + 1e-9 * (1 + std::abs(exact)));
      CHECK(summary.ci95[0] < summary.mean + 1e-12);
      CHECK(summary.ci95[1] > summary.mean - 1e-12);
    }
  }
}

TEST_CASE("Shipped scenarios: the plan's exact expected reward is at least every baseline's") {
  for (const std::string& file : ShippedScenarios()) {
    const hedge::Plan& plan = PlanOf(file);
    const hedge::Scenario& s = plan.scenario;
    for (const hedge::Baseline& b : hedge::StandardBaselines(s, /*max_straight_pairs=*/100)) {
      CAPTURE(file);
      CAPTURE(hedge::BaselineName(s, b));
      const hedge::PolicyTree pt = hedge::BuildBaseline(s, b);
      const double baseline = hedge::Evaluate(s, pt.tree, pt.policy).expected_reward;
      CHECK(plan.evaluation.expected_reward >= baseline - 1e-9 * (1 + std::abs(baseline)));
    }
  }
}

TEST_CASE(
    "Random scenarios: the simulator agrees with Evaluate under explicit and docs/model.md leaf "
    "rules") {
  // Baselines give policies with finish orders without planning; without their routes the
  // leaves follow docs/model.md's rules (lone survivor, final assignment) in both implementations.
  std::mt19937 rng(20240601);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int iteration = 0; iteration < 12; ++iteration) {
    hedge::Scenario s;
    const int n = 1 + static_cast<int>(rng() % 3), m = 1 + static_cast<int>(rng() % 3);
    const int k = static_cast<int>(rng() % 4);
    double t = 0.0;
    for (int j = 0; j < k; ++j) s.checkpoints.push_back(t += 0.5 + 4.0 * unit(rng));
    s.time_cost = 0.3 + unit(rng);
    for (int i = 0; i < n; ++i) {
      s.robots.push_back({"r" + std::to_string(i),
                          {20 * unit(rng) - 10, 20 * unit(rng) - 10},
                          0.5 + 2.0 * unit(rng),
                          0.4 * unit(rng)});
    }
    for (int d = 0; d < m; ++d) {
      s.destinations.push_back({"d" + std::to_string(d),
                                {20 * unit(rng) - 10, 20 * unit(rng) - 10},
                                5.0 + 20.0 * unit(rng)});
    }
    for (const hedge::Baseline& b : hedge::StandardBaselines(s)) {
      for (const bool model_leaves : {false, true}) {
        hedge::PolicyTree pt = hedge::BuildBaseline(s, b);
        if (model_leaves) pt.policy.routes.clear();
        CAPTURE(iteration);
        CAPTURE(hedge::BaselineName(s, b));
        CAPTURE(model_leaves);
        const double exact = hedge::Evaluate(s, pt.tree, pt.policy).expected_reward;
        const hedge::SimulationSummary summary =
            hedge::Simulate(s, pt.tree, pt.policy, Trials(100'000, 100 + iteration));
        CHECK(std::abs(summary.mean - exact) <=
              4.0 * summary.standard_error + 1e-9 * (1 + std::abs(exact)));
      }
    }
  }
}

// OnlineSimulator: any MissionPolicy decided at every checkpoint of every trial. The strong
// checks are against the tree Simulator, an independent walk of the same model: with the plan
// looked up (PlanPolicy) and with the online baselines, the numbers must be the same bits.
#include "hedge/online_simulate.h"

#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <string>
#include <vector>

#include <doctest/doctest.h>

#include "hedge/baselines.h"
#include "hedge/evaluate.h"
#include "hedge/mission.h"
#include "hedge/online_baselines.h"
#include "hedge/planner.h"
#include "hedge/policy.h"
#include "hedge/simulate.h"

#include "test_support.h"

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

const hedge::Plan& PlanOf(const std::string& file) {
  static std::map<std::string, hedge::Plan> plans;
  auto it = plans.find(file);
  if (it == plans.end()) {
    it = plans.emplace(file, hedge::Planner().Solve(hedge::test::LoadShipped(file))).first;
  }
  return it->second;
}

hedge::Simulator::Options Trials(std::int64_t trials, std::uint64_t seed, int threads = 2) {
  hedge::Simulator::Options options;
  options.trials = trials;
  options.seed = seed;
  options.num_threads = threads;
  options.running_average_points = 20;
  return options;
}

// Both summaries' numbers, bit for bit.
void CheckSameNumbers(const hedge::SimulationSummary& a, const hedge::SimulationSummary& b) {
  CHECK(a.trials == b.trials);
  CHECK(a.mean == b.mean);
  CHECK(a.standard_deviation == b.standard_deviation);
  CHECK(a.standard_error == b.standard_error);
  REQUIRE(a.running_average.size() == b.running_average.size());
  for (std::size_t q = 0; q < a.running_average.size(); ++q) {
    CHECK(a.running_average[q].trial == b.running_average[q].trial);
    CHECK(a.running_average[q].mean == b.running_average[q].mean);
  }
}

hedge::PlanPolicy::Options ExactLookup() {
  hedge::PlanPolicy::Options options;
  options.position_tolerance = 0.0;
  return options;
}

// The tree Simulator and the online one with the tree looked up: the same numbers, sampled and
// replayed.
void CheckPlanPolicyMatches(const hedge::Scenario& s, const hedge::PolicyTree& pt,
                            std::uint64_t seed, std::int64_t trials) {
  const hedge::Simulator tree(s, pt.tree, pt.policy);
  // Exact positions: nodes of one knowledge state (deaths at other times) can have waypoints
  // within PlanPolicy's default tolerance of each other (four_robots.yaml: 1e-9 apart).
  const hedge::PlanPolicy policy(s, pt.tree, pt.policy, ExactLookup());
  const hedge::OnlineSimulator online(s, policy);
  CheckSameNumbers(tree.Run(Trials(trials, seed)), online.Run(Trials(trials, seed)));
  std::vector<std::vector<double>> times;
  for (int t = 0; t < 300; ++t) times.push_back(tree.FailureTimes(seed + 1, t));
  CheckSameNumbers(tree.Replay(times, Trials(1, 0)), online.Replay(times, Trials(1, 0)));
}

}  // namespace

TEST_CASE(
    "OnlineSimulator with PlanPolicy: the tree Simulator's numbers on every shipped scenario") {
  for (const std::string& file : hedge::test::ShippedScenarios()) {
    CAPTURE(file);
    const hedge::Plan& plan = PlanOf(file);
    // 9,000 trials: three of the simulator's blocks, the last one short.
    CheckPlanPolicyMatches(plan.scenario, {plan.tree, plan.policy}, 5, 9000);
  }
}

TEST_CASE("OnlineSimulator with PlanPolicy: the tree Simulator's numbers on random scenarios") {
  std::mt19937 rng(1906);
  for (int iteration = 0; iteration < 8; ++iteration) {
    const int n = 2 + iteration % 2, m = 2 + iteration % 3, k = 1 + iteration % 3;
    // Destinations within reach: early finishes, and finishers that die before reporting.
    const hedge::Scenario s = hedge::test::RandomScenarioWithRate(rng, n, m, k, 0.15);
    CAPTURE(iteration);
    const hedge::Plan plan = hedge::Planner().Solve(s);
    CheckPlanPolicyMatches(s, {plan.tree, plan.policy}, 40 + iteration, 5000);
  }
  // A finisher that dies before reporting leaves its destination to the backup.
  const hedge::Scenario s = hedge::test::FinisherAndBackup();
  CheckPlanPolicyMatches(s, hedge::test::HeadForD1(s), 3, 6000);
}

TEST_CASE("Online reactive and fixed: the tree baselines' numbers for the same seed") {
  std::vector<hedge::Scenario> scenarios;
  for (const std::string& file : hedge::test::ShippedScenarios()) {
    scenarios.push_back(hedge::test::LoadShipped(file));
  }
  std::mt19937 rng(77);
  for (int iteration = 0; iteration < 10; ++iteration) {
    scenarios.push_back(hedge::test::RandomScenarioWithRate(rng, 2 + iteration % 4,
                                                            1 + iteration % 5, iteration % 4, 0.2));
  }
  scenarios.back().robots_may_idle = true;
  scenarios[scenarios.size() - 2].robots_may_idle = true;
  for (const hedge::Scenario& s : scenarios) {
    for (const hedge::BaselineKind kind :
         {hedge::BaselineKind::kReactive, hedge::BaselineKind::kFixed}) {
      CAPTURE(s.name);
      CAPTURE(hedge::ToString(kind));
      const hedge::PolicyTree pt = hedge::BuildBaseline(s, {.kind = kind});
      const auto policy = hedge::MakeOnlineBaseline(s, {.kind = kind});
      CheckSameNumbers(hedge::Simulator(s, pt.tree, pt.policy).Run(Trials(5000, 9)),
                       hedge::OnlineSimulator(s, *policy).Run(Trials(5000, 9)));
    }
  }
  CHECK_THROWS_WITH_AS(
      hedge::MakeOnlineBaseline(
          scenarios[0], {.kind = hedge::BaselineKind::kCommitted, .robot = 0, .destination = 0}),
      doctest::Contains("no online form"), std::invalid_argument);
}

TEST_CASE("OnlineSimulator: the numbers do not depend on the threads or on remembered decisions") {
  const hedge::Plan& plan = PlanOf("three_robots.yaml");
  const hedge::PlanPolicy policy(plan.scenario, plan.tree, plan.policy);
  const hedge::OnlineSimulator cached(plan.scenario, policy);
  hedge::OnlineSimulator::Options forgetful;
  forgetful.max_cached_decisions = 0;
  const hedge::OnlineSimulator uncached(plan.scenario, policy, forgetful);
  const auto one = cached.Run(Trials(3000, 4, 1));
  CheckSameNumbers(one, cached.Run(Trials(3000, 4, 2)));
  CheckSameNumbers(one, uncached.Run(Trials(3000, 4, 2)));
  // Shares of trials, in order, are the run.
  std::vector<double> rewards = cached.Rewards(4, 0, 1000, 2);
  const std::vector<double> rest = cached.Rewards(4, 1000, 3000, 1);
  rewards.insert(rewards.end(), rest.begin(), rest.end());
  CheckSameNumbers(one, hedge::Simulator::SummariseAsRun(Trials(3000, 4), rewards));
}

TEST_CASE("OnlineSimulator: a trace of hand-chosen failure times follows docs/model.md") {
  const hedge::Scenario s = hedge::test::FinisherAndBackup();
  const hedge::PolicyTree pt = hedge::test::HeadForD1(s);
  const hedge::PlanPolicy policy(s, pt.tree, pt.policy);
  const hedge::OnlineSimulator online(s, policy);
  // r1 completes d1 at 3 and dies at 4, before reporting at 5: not counted, d1 stays open;
  // r2, the lone survivor at tau_1, at (0, 8) + 5 (3, -8) / sqrt(73), completes d1 at sqrt(73)
  // and reports it at tau_2 = 10.
  const hedge::TrialTrace trace = online.TraceOf(std::vector<double>{4.0, kInf}, 3);
  CHECK(trace.trial == 3);
  CHECK(trace.reward == doctest::Approx(10.0 - std::sqrt(73.0)));
  REQUIRE(trace.checkpoints.size() == 2);
  CHECK(trace.checkpoints[0].time == 0.0);
  REQUIRE(trace.checkpoints[0].positions.size() == 2);
  CHECK(trace.checkpoints[0].positions[1].second == Eigen::Vector2d(0.0, 8.0));
  CHECK(trace.checkpoints[1].time == 5.0);
  REQUIRE(trace.checkpoints[1].positions.size() == 1);
  CHECK(trace.checkpoints[1].positions[0].first == 1);
  const Eigen::Vector2d r2 =
      Eigen::Vector2d(0.0, 8.0) + 5.0 * Eigen::Vector2d(3.0, -8.0) / std::sqrt(73.0);
  CHECK((trace.checkpoints[1].positions[0].second - r2).norm() < 1e-12);
  REQUIRE(trace.completions.size() == 2);
  const auto& first = trace.completions[0];
  CHECK(first.robot == 0);
  CHECK(first.destination == 0);
  CHECK(first.time == doctest::Approx(3.0));
  CHECK(first.reported_at == 5.0);
  CHECK_FALSE(first.counted);
  CHECK(first.reward == doctest::Approx(7.0));
  const auto& second = trace.completions[1];
  CHECK(second.robot == 1);
  CHECK(second.time == doctest::Approx(std::sqrt(73.0)));
  CHECK(second.reported_at == 10.0);
  CHECK(second.counted);
  // r1 dead at 2, before arriving: no completion of its own.
  const hedge::TrialTrace early = online.TraceOf(std::vector<double>{2.0, 9.0});
  REQUIRE(early.completions.size() == 1);
  CHECK(early.completions[0].robot == 1);
  CHECK_FALSE(early.completions[0].counted);  // r2 dies at 9, before reporting at 10
  CHECK(early.reward == 0.0);
  CHECK(hedge::TraceJsonLine(s, trace).starts_with("{\"trial\": 3, \"reward\": 1.45599625"));
}

TEST_CASE("OnlineSimulator: traces add up to the trials and their mean is the run's") {
  for (const std::string file : {"three_robots.yaml", "early_finish.yaml", "thesis_fig14.yaml"}) {
    CAPTURE(file);
    const hedge::Plan& plan = PlanOf(file);
    const hedge::Scenario& s = plan.scenario;
    const hedge::PlanPolicy policy(s, plan.tree, plan.policy, ExactLookup());
    const hedge::OnlineSimulator online(s, policy);
    const auto summary = online.Run(Trials(4096, 21));
    // Every waypoint of the plan at each checkpoint: the traced positions must be among them.
    std::vector<std::set<std::pair<double, double>>> waypoints(s.num_checkpoints() + 1);
    for (const hedge::BeliefNode& node : plan.tree.nodes()) {
      if (node.kind != hedge::NodeKind::kDecision) continue;
      for (int r = 0; r < s.num_robots(); ++r) {
        if (!hedge::Contains(node.alive, r)) continue;
        const Eigen::Vector2d w = plan.policy.waypoint(node.decision_index, r);
        waypoints[node.checkpoint + 1].emplace(w.x(), w.y());
      }
    }
    double sum = 0.0;
    for (std::int64_t t = 0; t < 4096; ++t) {
      const hedge::TrialTrace trace = online.Trace(21, t);
      double counted = 0.0;
      for (const auto& c : trace.completions) counted += c.counted ? c.reward : 0.0;
      CHECK(counted == doctest::Approx(trace.reward).epsilon(1e-12));
      CHECK(trace.reward == online.Trial(21, t));
      sum += trace.reward;
      for (const auto& checkpoint : trace.checkpoints) {
        for (const auto& [robot, at] : checkpoint.positions) {
          if (checkpoint.checkpoint == 0) {
            CHECK(at == s.robots[robot].start);
          } else {
            CHECK(waypoints[checkpoint.checkpoint].count({at.x(), at.y()}) == 1);
          }
        }
      }
    }
    CHECK(sum / 4096 == doctest::Approx(summary.mean).epsilon(1e-12));
  }
}

namespace {
// Sends every robot 100 units away in the first interval.
class TooFar : public hedge::MissionPolicy {
 public:
  explicit TooFar(const hedge::Scenario& s) : s_(s) {}
  using hedge::MissionPolicy::Next;
  hedge::Orders Next(const hedge::MissionState& state) const override {
    hedge::Orders orders;
    orders.orders.assign(s_.num_robots(), hedge::Order{});
    for (int r : state.alive) {
      orders.orders[r] = {hedge::OrderKind::kWaypoint, state.positions[r] + Eigen::Vector2d(100, 0),
                          -1};
    }
    return orders;
  }

 private:
  hedge::Scenario s_;
};
}  // namespace

TEST_CASE("OnlineSimulator: an order the model does not allow is refused, naming trial and robot") {
  const hedge::Scenario s = hedge::test::LoadShipped("thesis_exp1.yaml");
  const TooFar policy(s);
  const hedge::OnlineSimulator online(s, policy);
  CHECK_THROWS_WITH_AS(
      online.Run(Trials(10, 1, 1)),
      doctest::Contains("trial 0, checkpoint 0: the policy's order for r1 is a waypoint"),
      std::invalid_argument);
}

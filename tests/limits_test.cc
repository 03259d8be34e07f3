// Issue 20's limits in the library: a cancellation from another thread stops the planner, the
// approximate plan, one exact or approximate decision, a schedule search and a sweep (each
// forwards the StopCondition to every plan), the toward baselines' optimisation, the upper
// bound's enumeration and the Monte Carlo (tree and online, cutting the online trials in
// progress), with the best result so far, and the rule-based baselines, with StoppedError; the
// estimate's tree size; the solve count of 10 robots x 1 checkpoint.
#include <atomic>
#include <chrono>
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <doctest/doctest.h>

#include "hedge/approximate.h"
#include "hedge/baselines.h"
#include "hedge/bound.h"
#include "hedge/exact_policy.h"
#include "hedge/online_baselines.h"
#include "hedge/online_simulate.h"
#include "hedge/planner.h"
#include "hedge/schedule.h"
#include "hedge/simulate.h"
#include "hedge/sweep.h"
#include "families.h"  // bench/: the benchmarks' own family
#include "test_support.h"

namespace {

using Clock = std::chrono::steady_clock;

// Runs `body(stop)` on this thread and cancels its token from another after `after` seconds;
// returns the seconds from the cancellation to body's return.
template <typename Body>
double CancelAfter(double after, Body&& body) {
  hedge::CancellationToken token;
  Clock::time_point cancelled_at;
  std::thread canceller([&] {
    std::this_thread::sleep_for(std::chrono::duration<double>(after));
    cancelled_at = Clock::now();
    token.Cancel();
  });
  body(hedge::StopCondition().WithToken(token));
  const auto returned = Clock::now();
  canceller.join();
  return std::chrono::duration<double>(returned - cancelled_at).count();
}

// Generous: the bound under test is 0.1 s, but the test machine may be loaded; a search that
// ignored the token would run for tens of seconds.
constexpr double kSanitySeconds = 5.0;

// A plan stopped `late` seconds after its cancellation: cancelled, soon enough, drivable and
// valued exactly on its own tree.
void CheckCancelledPlan(const hedge::Scenario& scenario, const hedge::Plan& plan, double late) {
  CHECK(plan.summary.termination == hedge::PlanTermination::kCancelled);
  CHECK(late < kSanitySeconds);
  CHECK(hedge::IsDrivable(scenario, plan.tree, plan.policy, nullptr, 1e-6));
  CHECK(plan.evaluation.expected_reward ==
        doctest::Approx(hedge::Evaluate(scenario, plan.tree, plan.policy).expected_reward)
            .epsilon(1e-12));
}

}  // namespace

TEST_CASE("A cancelled plan returns the best plan so far, drivable and exactly valued") {
  const hedge::Scenario scenario = hedge::bench::ManyRobots(10, 2);
  hedge::Planner::Options options;
  options.max_seconds = 0.0;
  hedge::Plan plan;
  const double late = CancelAfter(0.5, [&](const hedge::StopCondition& stop) {
    plan = hedge::Planner(options).Solve(scenario, stop);
  });
  CheckCancelledPlan(scenario, plan, late);
}

TEST_CASE("An approximate plan cancelled from another thread is whole: reactive past the stop") {
  const hedge::Scenario scenario = hedge::bench::ManyRobots(10, 2);
  hedge::Plan plan;
  const double late = CancelAfter(0.5, [&](const hedge::StopCondition& stop) {
    plan = hedge::ApproximatePlan(scenario, {}, {}, stop);
  });
  CheckCancelledPlan(scenario, plan, late);
  CHECK(plan.summary.message.find("the others follow the reactive rule") != std::string::npos);
  CHECK(plan.tree.num_decision_nodes() == 1014);  // the whole tree (60,053 nodes)
}

TEST_CASE("An approximate plan stopped before its first decision is the reactive policy") {
  // Every decision node follows the reactive rule: the reactive baseline's waypoints on its own
  // tree (its leaves' routes aside), by an expired deadline and by a cancelled token.
  const hedge::Scenario scenario = hedge::bench::ManyRobots(5, 2);
  const hedge::PolicyTree reactive = hedge::ReactivePolicy(scenario);
  hedge::CancellationToken token;
  token.Cancel();
  for (const auto& [stop, termination] :
       {std::pair{hedge::StopCondition().WithToken(token), hedge::PlanTermination::kCancelled},
        std::pair{hedge::StopCondition().WithDeadline(Clock::now()),
                  hedge::PlanTermination::kTimeLimit}}) {
    const hedge::Plan plan = hedge::ApproximatePlan(scenario, {}, {}, stop);
    CHECK(plan.summary.termination == termination);
    CHECK(plan.summary.message.find("after 0 of ") != std::string::npos);
    CHECK(plan.tree.num_nodes() == reactive.tree.num_nodes());
    CHECK(plan.policy.waypoints == reactive.policy.waypoints);
  }
  // Not stopped, it decides every node itself (and differs from reactive: it hedges).
  const hedge::Plan planned = hedge::ApproximatePlan(scenario);
  CHECK(planned.summary.termination == hedge::PlanTermination::kConverged);
  CHECK(planned.policy.waypoints != reactive.policy.waypoints);
}

TEST_CASE("One approximate decision stops at its caller's stop condition") {
  // Six robots planned as one group: the decision is one exact 6 x 5 plan (about 11 s on one
  // thread, unstopped), which must stop inside.
  const hedge::Scenario scenario = hedge::bench::ManyRobots(6, 5);
  hedge::ApproximatePolicy::Options whole;
  whole.max_whole_team = 6;
  const hedge::ApproximatePolicy policy(scenario, whole);
  hedge::Orders orders;
  const double late = CancelAfter(0.05, [&](const hedge::StopCondition& stop) {
    orders = policy.Next(hedge::InitialState(scenario), stop);
  });
  CHECK(late < kSanitySeconds);
  REQUIRE(orders.orders.size() == 6);
  for (const hedge::Order& order : orders.orders)
    CHECK((order.kind == hedge::OrderKind::kWaypoint || order.kind == hedge::OrderKind::kFinish));
}

TEST_CASE("An exact decision stops at its caller's stop condition, called as a MissionPolicy") {
  // 10 robots x 2 checkpoints (60,053 nodes: the tree builds in well under the cancellation
  // even under the sanitizers) from 200 starts: about 25 s of wall time without a limit.
  const hedge::Scenario scenario = hedge::bench::ManyRobots(10, 2);
  hedge::Planner::Options options;
  options.max_seconds = 0.0;
  options.max_starts = 200;
  const hedge::ExactPolicy exact(scenario, options);
  const hedge::MissionPolicy& policy = exact;  // as the online simulator calls it
  hedge::Orders orders;
  const double late = CancelAfter(0.3, [&](const hedge::StopCondition& stop) {
    orders = policy.Next(hedge::InitialState(scenario), stop);
  });
  CHECK(late < kSanitySeconds);
  REQUIRE(orders.orders.size() == 10);
  for (const hedge::Order& order : orders.orders) CHECK(order.kind == hedge::OrderKind::kWaypoint);
  CHECK(std::isfinite(orders.expected_reward));
}

TEST_CASE("A stopped approximate decision is not remembered: the next call decides in full") {
  // Rollout scoring and the search run here (four robots in pairs); stopped before it starts,
  // the decision is the first partition's group plans as they stood, which differ from the
  // whole decision. Had the policy remembered them (its group plans or its decision), the call
  // without a stop would give them again instead of a fresh policy's.
  const hedge::Scenario scenario = hedge::bench::ManyRobots(4, 3);
  const hedge::MissionState root = hedge::InitialState(scenario);
  const hedge::ApproximatePolicy policy(scenario);
  hedge::CancellationToken token;
  token.Cancel();
  const hedge::Orders stopped = policy.Next(root, hedge::StopCondition().WithToken(token));
  const hedge::Orders whole = policy.Next(root);
  const hedge::Orders fresh = hedge::ApproximatePolicy(scenario).Next(root);
  REQUIRE(stopped.orders.size() == fresh.orders.size());
  bool differs = false;
  for (std::size_t r = 0; r < fresh.orders.size(); ++r) {
    CHECK(whole.orders[r].kind == fresh.orders[r].kind);
    CHECK(whole.orders[r].position == fresh.orders[r].position);
    CHECK(whole.orders[r].destination == fresh.orders[r].destination);
    differs = differs || stopped.orders[r].position != fresh.orders[r].position ||
              stopped.orders[r].kind != fresh.orders[r].kind;
  }
  CHECK(whole.expected_reward == fresh.expected_reward);
  CHECK(differs);  // else the check above could not tell
}

TEST_CASE("A Monte Carlo run stops at its caller's stop condition, with the trials done") {
  const hedge::Scenario scenario = hedge::bench::ManyRobots(8, 2);
  const hedge::PolicyTree reactive = hedge::ReactivePolicy(scenario);
  const hedge::Simulator simulator(scenario, reactive.tree, reactive.policy);
  hedge::Simulator::Options options;
  // 2^28 trials in 65,536 blocks of 4,096 (tens of seconds, unstopped).
  options.trials = std::int64_t{1} << 28;
  options.num_threads = 2;
  // Stopped before it starts (a Ctrl-C during the plan or a baseline): only the first block,
  // by a cancelled token and by an expired deadline; the trials are Run's first ones.
  hedge::CancellationToken token;
  token.Cancel();
  const std::int64_t block = options.trials / hedge::Simulator::NumBlocks(options.trials);
  for (const auto& [stop, termination] :
       {std::pair{hedge::StopCondition().WithToken(token),
                  hedge::SimulationTermination::kCancelled},
        std::pair{hedge::StopCondition().WithDeadline(Clock::now()),
                  hedge::SimulationTermination::kTimeLimit}}) {
    const hedge::Simulator::Summary summary = simulator.Run(options, stop);
    CHECK(summary.termination == termination);
    CHECK(summary.trials == block);
    hedge::Simulator::Options first = options;
    first.trials = block;
    CHECK(summary.mean == simulator.Run(first).mean);
  }
  // From another thread, mid-run.
  hedge::Simulator::Summary summary;
  const double late = CancelAfter(
      0.3, [&](const hedge::StopCondition& stop) { summary = simulator.Run(options, stop); });
  CHECK(summary.termination == hedge::SimulationTermination::kCancelled);
  CHECK(summary.trials > block);
  CHECK(summary.trials % block == 0);
  CHECK(late < kSanitySeconds);
  // No stop: the same numbers as before (the stop changes which trials run, not what they give).
  options.trials = 3 * block;
  const hedge::Simulator::Summary whole = simulator.Run(options);
  const hedge::Simulator::Summary checked = simulator.Run(options, hedge::StopCondition());
  CHECK(whole.termination == hedge::SimulationTermination::kCompleted);
  CHECK(whole.mean == checked.mean);
}

TEST_CASE("Online trials stop at the caller's stop condition: the leading rewards") {
  const hedge::Scenario scenario = hedge::bench::ManyRobots(6, 2);
  const hedge::ReactiveMissionPolicy policy(scenario);
  const hedge::OnlineSimulator simulator(scenario, policy);
  const std::int64_t trials = std::int64_t{1} << 22;  // tens of seconds, unstopped
  hedge::CancellationToken token;
  token.Cancel();
  // Already stopped: none (a trial of a large team can take seconds).
  CHECK(simulator.Rewards(1, 0, trials, 2, hedge::StopCondition().WithToken(token)).empty());
  std::vector<double> some;
  const double late = CancelAfter(0.3, [&](const hedge::StopCondition& stop) {
    some = simulator.Rewards(1, 0, trials, 2, stop);
  });
  CHECK(late < kSanitySeconds);
  CHECK(some.size() > 1);
  CHECK(static_cast<std::int64_t>(some.size()) < trials);
  // The leading trials, the same as unstopped.
  const std::vector<double> again = simulator.Rewards(1, 0, 100, 2);
  for (std::size_t t = 0; t < std::min<std::size_t>(100, some.size()); ++t)
    CHECK(some[t] == again[t]);
  // Memory follows the trials done, not those asked: 10^11 (800 GB of rewards) runs and stops.
  std::vector<double> many;
  const double many_late = CancelAfter(0.3, [&](const hedge::StopCondition& stop) {
    many = simulator.Rewards(1, 0, std::int64_t{100'000'000'000}, 2, stop);
  });
  CHECK(many_late < kSanitySeconds);
  REQUIRE(many.size() > 100);
  for (std::size_t t = 0; t < 100; ++t) CHECK(many[t] == again[t]);
}

TEST_CASE("Online runs, replays and traces stop at the caller's stop condition") {
  const hedge::Scenario scenario = hedge::bench::ManyRobots(6, 2);
  const hedge::ReactiveMissionPolicy policy(scenario);
  const hedge::OnlineSimulator simulator(scenario, policy);
  hedge::Simulator::Options options;
  options.trials = std::int64_t{1} << 22;  // tens of seconds, unstopped
  options.num_threads = 2;
  hedge::Simulator::Summary summary;
  const double late = CancelAfter(
      0.3, [&](const hedge::StopCondition& stop) { summary = simulator.Run(options, stop); });
  CHECK(late < kSanitySeconds);
  CHECK(summary.termination == hedge::SimulationTermination::kCancelled);
  CHECK(summary.requested_trials == options.trials);
  REQUIRE(summary.trials >= 1);
  CHECK(summary.trials < options.trials);
  // The summary is of the leading trials, as the unstopped rewards give them.
  const std::vector<double> leading = simulator.Rewards(options.seed, 0, summary.trials, 2);
  double sum = 0.0;
  for (const double reward : leading) sum += reward;
  CHECK(summary.mean == doctest::Approx(sum / static_cast<double>(leading.size())).epsilon(1e-12));

  hedge::CancellationToken token;
  token.Cancel();
  const hedge::StopCondition cancelled = hedge::StopCondition().WithToken(token);
  const std::vector<std::vector<double>> failure_times(
      1000, std::vector<double>(6, std::numeric_limits<double>::infinity()));
  // Already stopped: no trial, and a summary that says so (mean undefined).
  const hedge::Simulator::Summary replay = simulator.Replay(failure_times, options, cancelled);
  CHECK(replay.termination == hedge::SimulationTermination::kCancelled);
  CHECK(replay.trials == 0);
  CHECK(replay.requested_trials == 1000);
  CHECK(std::isnan(replay.mean));
  CHECK(std::isnan(replay.standard_error));
  CHECK(replay.running_average.empty());
  CHECK(replay.message == "cancelled after 0 of 1000 trials");
  CHECK(simulator.Rewards(failure_times, 2, cancelled).empty());
  CHECK(simulator.Traces(1, 0, 1000, 2, cancelled).empty());
  CHECK(simulator.Traces(failure_times, 2, cancelled).empty());
  const hedge::Simulator::Summary run = simulator.Run(options, cancelled);
  CHECK(run.trials == 0);
  CHECK(run.termination == hedge::SimulationTermination::kCancelled);
  // Unstopped, a replay runs every trial.
  const hedge::Simulator::Summary whole = simulator.Replay(failure_times, options);
  CHECK(whole.termination == hedge::SimulationTermination::kCompleted);
  CHECK(whole.trials == 1000);
}

namespace {
// The reactive orders, after waiting up to wait_seconds at every state where someone has failed;
// cut short by its stop, every robot idles instead, so that a cut decision counted in a result or
// remembered by the simulator would change a reward.
class WaitingPolicy : public hedge::MissionPolicy {
 public:
  explicit WaitingPolicy(const hedge::Scenario& scenario)
      : reactive_(scenario), robots_(scenario.num_robots()) {}
  hedge::Orders Next(const hedge::MissionState& state) const override {
    return Next(state, hedge::StopCondition());
  }
  hedge::Orders Next(const hedge::MissionState& state,
                     const hedge::StopCondition& stop) const override {
    if (static_cast<int>(state.alive.size() + state.finished.size()) < robots_) {
      const auto until = Clock::now() + std::chrono::duration<double>(wait_seconds.load());
      while (Clock::now() < until) {
        if (stop.ShouldStop()) {
          ++cut;
          hedge::Orders idle = reactive_.Next(state);
          for (hedge::Order& order : idle.orders) order = hedge::Order{};
          return idle;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      }
    }
    return reactive_.Next(state);
  }
  mutable std::atomic<double> wait_seconds{2.0 * kSanitySeconds};
  mutable std::atomic<int> cut{0};

 private:
  hedge::ReactiveMissionPolicy reactive_;
  int robots_;
};
}  // namespace

TEST_CASE("Online trials in progress at a stop are cut and dropped, the first too") {
  const hedge::Scenario scenario = hedge::bench::ManyRobots(4, 2);
  const WaitingPolicy policy(scenario);
  const hedge::OnlineSimulator simulator(scenario, policy);
  // Trial 0: nobody fails (no waiting). Every later trial: robot 0 fails before tau_1, so each of
  // them waits at tau_1 until its cut, far longer than the sanity bound without one.
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<std::vector<double>> failure_times(1000,
                                                 {0.5 * scenario.CheckpointTime(1), inf, inf, inf});
  failure_times[0].assign(4, inf);

  // Trial 0 without a failure is kept. With robot 0 failing in it too, it waits like the rest
  // and is cut as well, and none is left.
  hedge::Simulator::Options options;
  options.num_threads = 2;
  options.max_seconds = 0.3;
  for (const bool first_waits : {false, true}) {
    CAPTURE(first_waits);
    if (first_waits) failure_times[0] = failure_times[1];
    const std::size_t kept = first_waits ? 0 : 1;
    const int cuts = policy.cut.load();
    std::vector<double> rewards;
    const double late = CancelAfter(0.3, [&](const hedge::StopCondition& stop) {
      rewards = simulator.Rewards(failure_times, 2, stop);
    });
    CHECK(late < kSanitySeconds);
    CHECK(policy.cut.load() > cuts);  // the stop reached the decisions in progress
    REQUIRE(rewards.size() == kept);  // and their trials were dropped
    if (kept == 1) CHECK(rewards[0] == simulator.Reward(failure_times[0]));

    // The time limit cuts them too.
    const auto start = Clock::now();
    const hedge::Simulator::Summary replay = simulator.Replay(failure_times, options);
    CHECK(std::chrono::duration<double>(Clock::now() - start).count() < kSanitySeconds);
    CHECK(replay.termination == hedge::SimulationTermination::kTimeLimit);
    CHECK(replay.trials == static_cast<std::int64_t>(kept));
    if (kept == 0) CHECK(std::isnan(replay.mean));
  }

  // No cut decision was remembered: trial 1, now decided in full, asks the policy again at tau_1
  // and gives what a fresh simulator gives, not the idle orders of its cut.
  policy.wait_seconds = 0.0;
  const std::int64_t calls = simulator.policy_calls();
  const double again = simulator.Reward(failure_times[1]);
  CHECK(simulator.policy_calls() > calls);
  CHECK(again == hedge::OnlineSimulator(scenario, policy).Reward(failure_times[1]));
}

TEST_CASE("A rule-based baseline stopped from another thread throws StoppedError") {
  // 17 robots x 1 checkpoint: 131,073 nodes, each leaf one assignment (about half a second).
  const hedge::Scenario scenario = hedge::bench::ManyRobots(17, 1);
  for (const hedge::BaselineKind kind :
       {hedge::BaselineKind::kReactive, hedge::BaselineKind::kFixed,
        hedge::BaselineKind::kCommitted}) {
    const hedge::Baseline baseline{.kind = kind, .robot = 0, .destination = 0};
    CAPTURE(hedge::BaselineName(scenario, baseline));
    std::optional<hedge::StopCondition::Reason> reason;
    const double late = CancelAfter(0.005, [&](const hedge::StopCondition& stop) {
      try {
        hedge::BuildBaseline(scenario, baseline, {}, nullptr, stop);
      } catch (const hedge::StoppedError& e) {
        reason = e.reason();
        CHECK(std::string(e.what()).find(std::string(hedge::ToString(kind))) != std::string::npos);
      }
    });
    CHECK(late < kSanitySeconds);
    // Stopped within its first few milliseconds (building the tree alone takes longer).
    REQUIRE(reason.has_value());
    CHECK(*reason == hedge::StopCondition::Reason::kCancelled);
    // An expired deadline stops it before its first node.
    CHECK_THROWS_AS(hedge::BuildBaseline(scenario, baseline, {}, nullptr,
                                         hedge::StopCondition().WithDeadline(Clock::now())),
                    hedge::StoppedError);
  }
  // A stop that never comes changes nothing.
  const hedge::Scenario small = hedge::bench::ManyRobots(5, 2);
  const hedge::PolicyTree plain = hedge::ReactivePolicy(small);
  const hedge::PolicyTree watched = hedge::ReactivePolicy(
      small, {}, hedge::StopCondition().WithToken(hedge::CancellationToken()));
  CHECK(watched.policy.waypoints == plain.policy.waypoints);
  CHECK(watched.policy.routes == plain.policy.routes);
}

TEST_CASE("A schedule search cancelled from another thread stops, with its inner plans") {
  const hedge::Scenario scenario = hedge::bench::ManyRobots(6, 2);
  hedge::ScheduleOptimizer::Options options;
  options.checkpoints = 3;
  hedge::ScheduleOptimizer::Result result;
  const double late = CancelAfter(0.5, [&](const hedge::StopCondition& stop) {
    result = hedge::ScheduleOptimizer(options).Optimize(scenario, stop);
  });
  CHECK(result.summary.termination == hedge::ScheduleTermination::kCancelled);
  CHECK(late < kSanitySeconds);
  REQUIRE(result.best.checkpoints.size() == 3);
  CHECK(std::isfinite(result.best.expected_reward));
  CHECK(result.plan.evaluation.expected_reward <= result.best.expected_reward + 1e-12);
}

TEST_CASE("A sweep cancelled from another thread returns the points planned so far") {
  const hedge::Scenario scenario = hedge::bench::ManyRobots(6, 2);
  hedge::SweepSpec spec;
  spec.parameter = hedge::SweepParameter::kSurvival;
  spec.target = "r1";
  spec.range = {0.0, 1.0, 51};
  hedge::SweepResult sweep;
  const double late = CancelAfter(0.5, [&](const hedge::StopCondition& stop) {
    sweep = hedge::RunSweep(scenario, spec, {}, {}, stop);
  });
  CHECK(sweep.stopped == hedge::StopCondition::Reason::kCancelled);
  CHECK(late < kSanitySeconds);
  CHECK(sweep.points.size() >= 1);
  CHECK(sweep.points.size() < 51);
  // Without a stop the sweep of a quick scenario runs to its end.
  spec.range = {0.0, 1.0, 3};
  spec.jump_bisections = 0;
  const hedge::SweepResult full = hedge::RunSweep(hedge::bench::ManyRobots(3, 1), spec);
  CHECK(full.stopped == hedge::StopCondition::Reason::kNone);
  CHECK(full.points.size() == 3);
}

TEST_CASE("A toward baseline cancelled from another thread returns its best policy so far") {
  // 8 robots x 2 checkpoints: its 8 starts' solves take several CPU seconds.
  const hedge::Scenario scenario = hedge::bench::ManyRobots(8, 2);
  hedge::TowardSummary summary;
  hedge::PolicyTree toward;
  const double late = CancelAfter(0.5, [&](const hedge::StopCondition& stop) {
    hedge::TowardOptions options;
    options.stop = stop;
    toward = hedge::TowardPolicy(scenario, 0, 0, {}, options, &summary);
  });
  CHECK(summary.termination == hedge::TowardTermination::kCancelled);
  CHECK(late < kSanitySeconds);
  CHECK(summary.num_starts == 8);  // 8^7 combinations > max_starts: each destination for all
  CHECK(summary.num_solves < summary.num_starts);
  CHECK(hedge::IsDrivable(scenario, toward.tree, toward.policy, nullptr, 1e-6));
  CHECK(summary.expected_reward ==
        doctest::Approx(hedge::Evaluate(scenario, toward.tree, toward.policy).expected_reward)
            .epsilon(1e-12));
}

TEST_CASE("An upper bound cancelled from another thread is a partial bound, above the exact one") {
  // 17 robots x 1 checkpoint: 2^17 failure patterns, each an assignment of 17 robots.
  const hedge::Scenario scenario = hedge::bench::ManyRobots(17, 1);
  hedge::BoundOptions options;
  options.max_exact_patterns = std::int64_t{1} << 17;
  const hedge::Bound exact = hedge::UpperBound(scenario, options);
  REQUIRE(exact.method == "clairvoyant-exact");
  REQUIRE(exact.num_patterns == options.max_exact_patterns);
  hedge::Bound partial;
  const double late = CancelAfter(0.05, [&](const hedge::StopCondition& stop) {
    partial = hedge::UpperBound(scenario, options, stop);
  });
  CHECK(late < kSanitySeconds);
  CHECK(partial.method == "clairvoyant-partial");
  CHECK(partial.num_patterns < exact.num_patterns);
  CHECK(partial.num_patterns % 64 == 0);  // checked every 64 patterns
  // Still a bound: the patterns not reached count at the no-failure matching, above each one.
  CHECK(partial.value >= exact.value - 1e-9);
  CHECK(partial.value <= exact.no_failure_value);
}

TEST_CASE("Planner::Estimate: the tree's size without building it, and a positive time") {
  for (const auto& [n, k] : {std::pair{3, 2}, {5, 3}, {12, 1}}) {
    const hedge::Scenario scenario = hedge::bench::ManyRobots(n, k);
    const hedge::SolveEstimate estimate = hedge::Planner().Estimate(scenario);
    const hedge::BeliefTree tree = hedge::BeliefTree::Build(scenario);
    CHECK(estimate.tree.nodes == tree.num_nodes());
    CHECK(estimate.tree.decision_nodes == tree.num_decision_nodes());
    CHECK(estimate.seconds > 0.0);
    CHECK(estimate.within_limits);
    CHECK_FALSE(estimate.basis.empty());
  }
  // Two robots have their own fit (they plan from coarser levels).
  CHECK(hedge::Planner().Estimate(hedge::bench::ManyRobots(2, 64)).basis.find("of two robots") !=
        std::string::npos);
  // One robot: nothing to optimise.
  CHECK(hedge::Planner().Estimate(hedge::bench::ManyRobots(1, 3)).seconds == 0.0);
}

TEST_CASE("10 robots x 1 checkpoint: the solve count is pinned") {
  // A count, not a time (bench/ measures the time): it moves only when the search changes,
  // and then docs/benchmarks.md's table should be measured again.
  hedge::Planner::Options options;
  options.max_seconds = 0.0;
  const hedge::Plan plan = hedge::Planner(options).Solve(hedge::bench::ManyRobots(10, 1));
  CHECK(plan.summary.termination == hedge::PlanTermination::kConverged);
  CHECK(plan.summary.num_continuous_solves == 9200);
}

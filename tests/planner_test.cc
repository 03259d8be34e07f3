#include "hedge/io/scenario_file.h"
#include "hedge/planner.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <numeric>
#include <random>
#include <thread>
#include <chrono>

#include <fmt/format.h>

#include "hedge/policy.h"

#include "test_support.h"

#include <doctest/doctest.h>

namespace {

using hedge::test::BruteForceAssignment;
using hedge::test::RandomScenarioWithRate;

}  // namespace

TEST_CASE("Planner::Options: the defaults are valid and bad values are named") {
  std::string why;
  CHECK(hedge::Planner::Options{}.IsValid(&why));
  hedge::Planner::Options options;
  options.max_starts = 0;
  CHECK_FALSE(options.IsValid(&why));
  CHECK(why == "max_starts = 0: must be >= 1");
  CHECK_THROWS_WITH_AS(hedge::Planner{options}, doctest::Contains("max_starts = 0"),
                       std::invalid_argument);
}

TEST_CASE("Planner::Options: 0 means no time limit and every hardware thread") {
  hedge::Planner::Options options;
  options.max_seconds = 0.0;
  options.num_threads = 0;
  std::string why;
  CHECK(options.IsValid(&why));
  const hedge::Scenario s = hedge::test::LoadShipped("three_robots.yaml");
  const hedge::Plan unlimited = hedge::Planner(options).Solve(s);
  CHECK(unlimited.summary.termination == hedge::PlanTermination::kConverged);
  // The thread count does not change the plan (see below), nor does an unreached limit.
  CHECK(unlimited.evaluation.expected_reward ==
        hedge::Planner().Solve(s).evaluation.expected_reward);
  options.max_seconds = -1.0;
  CHECK_FALSE(options.IsValid(&why));
  CHECK(why == "max_seconds = -1: must be >= 0 (0 = no limit)");
  options.max_seconds = 0.0;
  options.num_threads = -2;
  CHECK_FALSE(options.IsValid(&why));
  CHECK(why == "num_threads = -2: must be >= 0 (0 = every hardware thread)");
}

TEST_CASE("Planner::Summary: holds the options used and counts the unconverged solves") {
  const hedge::Scenario s = hedge::test::LoadShipped("thesis_fig14.yaml");
  hedge::Planner::Options options;
  options.max_starts = 3;
  const hedge::Plan plan = hedge::Planner(options).Solve(s);
  CHECK(plan.summary.options.max_starts == 3);
  CHECK(plan.is_success());
  CHECK(plan.summary.num_unconverged_solves >= 0);
  CHECK(plan.summary.num_unconverged_solves <= plan.summary.num_continuous_solves);
  CHECK(plan.summary.FullReport().find("max starts           3") != std::string::npos);
  // The interior-point solve, left unset, is used for teams of three or more that can finish
  // early only (field_mdrs: three rovers, some destinations within reach before the end), and
  // the summary says which; set, it is used as set.
  CHECK(plan.summary.options.interior_point == false);
  CHECK(hedge::Planner()
            .Solve(hedge::test::LoadShipped("field_mdrs.yaml"))
            .summary.options.interior_point == true);
  CHECK(hedge::Planner()
            .Solve(hedge::test::LoadShipped("three_robots.yaml"))
            .summary.options.interior_point == false);
  hedge::Planner::Options forced = options;
  forced.interior_point = true;
  CHECK(hedge::Planner(forced).Solve(s).summary.options.interior_point == true);
  // One L-BFGS iteration cannot converge from the straight starts: every solve counts.
  options.max_lbfgs_iterations = 1;
  const hedge::Plan cut = hedge::Planner(options).Solve(s);
  CHECK(cut.summary.num_unconverged_solves > 0);
  CHECK(cut.summary.FullReport().find(fmt::format(
            "({} unconverged)", cut.summary.num_unconverged_solves)) != std::string::npos);
  // No decision node (one robot): nothing to optimise counts as success.
  hedge::Scenario one = s;
  one.robots.resize(1);
  CHECK(hedge::Planner().Solve(one).is_success());
  CHECK(hedge::Planner().Solve(one).summary.termination ==
        hedge::PlanTermination::kNothingToOptimise);
}

TEST_CASE("Planner: with every failure rate zero the plan is the plain optimal assignment") {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 12; ++trial) {
    const int n = 2 + trial % 2, m = 2 + trial % 3, k = 1 + trial % 3;
    const hedge::Scenario s = RandomScenarioWithRate(rng, n, m, k, 0.0);
    CAPTURE(trial);
    const hedge::Plan plan = hedge::Planner().Solve(s);
    CHECK(plan.evaluation.expected_reward ==
          doctest::Approx(BruteForceAssignment(s)).epsilon(1e-9));
    // Straight paths at full speed: every waypoint of the all-alive chain is on the line from
    // the start to the destination the robot is finally assigned.
    const auto everyone = std::find_if(
        plan.evaluation.outcomes.begin(), plan.evaluation.outcomes.end(), [&](const auto& o) {
          return plan.tree.node(o.node).kind == hedge::NodeKind::kFinal &&
                 plan.tree.node(o.node).alive == plan.tree.node(0).alive;
        });
    REQUIRE(everyone != plan.evaluation.outcomes.end());
    const hedge::Outcome& last = *everyone;
    for (const hedge::Route& route : last.routes) {
      const Eigen::Vector2d start = s.robots[route.robot].start;
      const double distance = (s.destinations[route.destination].position - start).norm();
      const double straight_arrival = distance / s.robots[route.robot].speed;
      CHECK(route.arrival == doctest::Approx(straight_arrival).epsilon(1e-9));
    }
  }
}

TEST_CASE("Planner: no checkpoint means the plain optimal assignment from the starts") {
  std::mt19937 rng(9);
  for (int trial = 0; trial < 10; ++trial) {
    hedge::Scenario s = RandomScenarioWithRate(rng, 1 + trial % 4, 1 + trial % 3, 0, 0.3);
    const hedge::Plan plan = hedge::Planner().Solve(s);
    CHECK(plan.summary.termination == hedge::PlanTermination::kNothingToOptimise);
    CHECK(plan.evaluation.expected_reward ==
          doctest::Approx(BruteForceAssignment(s)).epsilon(1e-12));
  }
}

hedge::Scenario OneDestination(double distance) {
  hedge::Scenario s;
  s.checkpoints = {5.0, 10.0};
  s.robots = {{"r1", {0.0, 0.0}, 1.0, 0.1}};
  s.destinations = {{"d1", {distance, 0.0}, 10.0}};
  return s;
}

TEST_CASE("Planner: a lone robot's reward counts only if it survives to its report") {
  // Arrives at 3, reports at tau_1 = 5: exp(-0.1 * 5) * (10 - 3).
  CHECK(hedge::Planner().Solve(OneDestination(3.0)).evaluation.expected_reward ==
        doctest::Approx(std::exp(-0.5) * 7.0).epsilon(1e-12));
  // Arrives at 7, reports at tau_2 = 10: exp(-0.1 * 10) * (10 - 7).
  CHECK(hedge::Planner().Solve(OneDestination(7.0)).evaluation.expected_reward ==
        doctest::Approx(std::exp(-1.0) * 3.0).epsilon(1e-12));
}

TEST_CASE("Planner: a lone robot weighs each destination by its chance to report") {
  hedge::Scenario s = OneDestination(3.0);
  // 14 - 6 = 8 beats 10 - 3 = 7, but it reports at tau_2 = 10 instead of tau_1 = 5:
  // exp(-1) * 8 = 2.94 < exp(-0.5) * 7 = 4.25.
  s.destinations.push_back({"d2", {-6.0, 0.0}, 14.0});
  const hedge::Plan plan = hedge::Planner().Solve(s);
  CHECK(plan.evaluation.expected_reward == doctest::Approx(std::exp(-0.5) * 7.0).epsilon(1e-12));
  CHECK(plan.evaluation.outcomes.at(0).routes.at(0).destination == 0);
}

TEST_CASE("Planner: a robot that can finish before the first checkpoint does") {
  // r1 finishes d1 at t = 3 (reported at 5); r2 is far from d1 and drives straight to d2,
  // arriving at 20 after the last checkpoint. Nothing couples them, so
  // E = exp(-5 lambda1) (10 - 3) + exp(-10 lambda2) (30 - 20).
  hedge::Scenario s;
  s.checkpoints = {5.0, 10.0};
  s.robots = {{"r1", {0.0, 0.0}, 1.0, 0.1}, {"r2", {50.0, 20.0}, 1.0, 0.05}};
  s.destinations = {{"d1", {3.0, 0.0}, 10.0}, {"d2", {50.0, 0.0}, 30.0}};
  const hedge::Plan plan = hedge::Planner().Solve(s);
  CHECK(plan.evaluation.expected_reward ==
        doctest::Approx(7.0 * std::exp(-0.5) + 10.0 * std::exp(-0.5)).epsilon(1e-9));
  REQUIRE(plan.evaluation.finishes.size() == 1);
  const hedge::Route& finish = plan.evaluation.finishes[0].routes.at(0);
  CHECK(finish.robot == 0);
  CHECK(finish.destination == 0);
  CHECK(finish.arrival == doctest::Approx(3.0));
  CHECK(finish.completion_probability == doctest::Approx(std::exp(-0.5)));
  CHECK(hedge::IsDrivable(s, plan.tree, plan.policy, nullptr));
}

TEST_CASE("Planner: a destination whose finisher dies before reporting is completed by another") {
  // One destination. r1 finishes it at t = 3; if r1 is alive at tau_1 = 5 the reward counts
  // and d1 closes, else d1 stays open and r2 (sqrt(73) away, heading for it during the first
  // interval) completes it at sqrt(73), reporting at tau_2 = 10:
  // E = p1 * 7 + (1 - p1) * p2 * exp(-5 lambda2) * (10 - sqrt(73)).
  hedge::Scenario s;
  s.checkpoints = {5.0, 10.0};
  s.robots = {{"r1", {0.0, 0.0}, 1.0, 0.1}, {"r2", {0.0, 8.0}, 1.0, 0.05}};
  s.destinations = {{"d1", {3.0, 0.0}, 10.0}};
  const double p1 = std::exp(-0.5), p2 = std::exp(-0.25);
  const double expected = p1 * 7.0 + (1 - p1) * p2 * p2 * (10.0 - std::sqrt(73.0));
  const hedge::Plan plan = hedge::Planner().Solve(s);
  CHECK(plan.evaluation.expected_reward == doctest::Approx(expected).epsilon(1e-9));
  // The outcome where r1 died and r2 is alone at tau_1: r2 goes to d1.
  bool found = false;
  for (const hedge::Outcome& o : plan.evaluation.outcomes) {
    const hedge::BeliefNode& node = plan.tree.node(o.node);
    if (node.checkpoint != 1 || node.alive != 0b10u || node.dead != 0b01u) continue;
    found = true;
    CHECK(node.closed == 0u);
    REQUIRE(o.routes.size() == 1);
    CHECK(o.routes[0].destination == 0);
    CHECK(o.routes[0].arrival == doctest::Approx(std::sqrt(73.0)).epsilon(1e-6));
  }
  CHECK(found);
}

TEST_CASE("Planner: an invalid scenario throws ScenarioError naming the field") {
  hedge::Scenario s;
  s.checkpoints = {5.0};
  s.robots = {{"r1", {0.0, 10.0}, 1.0, -0.2}};
  s.destinations = {{"d1", {10.0, 0.0}, 1.0}};
  CHECK_THROWS_WITH_AS(hedge::Planner().Solve(s),
                       doctest::Contains("robots[0].failure_rate = -0.2"), hedge::ScenarioError);
}

TEST_CASE("Planner: the plan's waypoints are reachable and the summary describes the solve") {
  std::mt19937 rng(13);
  const hedge::Scenario s = RandomScenarioWithRate(rng, 3, 3, 2, 0.2);
  const hedge::Plan plan = hedge::Planner().Solve(s);
  CHECK(hedge::IsDrivable(s, plan.tree, plan.policy, nullptr));
  CHECK(plan.summary.num_decision_nodes == plan.tree.num_decision_nodes());
  CHECK(plan.summary.expected_reward == plan.evaluation.expected_reward);
  CHECK(plan.summary.termination == hedge::PlanTermination::kConverged);
  CHECK(plan.summary.iterations > 0);
  CHECK(plan.summary.BriefReport().find("converged") != std::string::npos);
  CHECK(plan.summary.FullReport().find("continuous solves") != std::string::npos);
  // Never worse than heading straight for any starting assignment.
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) {
      for (int c = 0; c < 3; ++c) {
        if (a == b || b == c || a == c) continue;
        const auto straight = hedge::StraightPolicy(s, {a, b, c});
        CHECK(plan.evaluation.expected_reward >=
              hedge::Evaluate(s, straight.tree, straight.policy).expected_reward - 1e-12);
      }
    }
  }
}

TEST_CASE("PlanTermination: ToString and ParsePlanTermination round-trip") {
  for (auto t : {hedge::PlanTermination::kConverged, hedge::PlanTermination::kNoConvergence,
                 hedge::PlanTermination::kNothingToOptimise, hedge::PlanTermination::kTimeLimit}) {
    CHECK(hedge::ParsePlanTermination(hedge::ToString(t)) == t);
  }
  CHECK_THROWS_AS(hedge::ParsePlanTermination("done"), std::invalid_argument);
}

namespace {

// Figure 14's robots with k evenly spaced checkpoints in (0, 6].
hedge::Scenario EvenlySpaced(int k) {
  hedge::Scenario s;
  for (int j = 1; j <= k; ++j) s.checkpoints.push_back(6.0 * j / k);
  s.robots = {{"r1", {0.0, 10.0}, 1.0, std::log(2.0) / 6.0},
              {"r2", {10.0, 10.0}, 1.0, std::log(10.0 / 3.0) / 6.0}};
  s.destinations = {{"d1", {-10.0, 0.0}, 10.0}, {"d2", {10.0, 0.0}, 15.0}};
  return s;
}

}  // namespace

TEST_CASE("Planner: more news never hurts: adding checkpoints between existing ones") {
  // Doubling the evenly spaced checkpoints keeps the old ones, so a plan for k is feasible for
  // 2k with news ignored: the expected reward cannot drop. Past the enumeration limit this
  // exercises the coarse-to-fine start.
  double previous = -INFINITY;
  for (int k = 1; k <= 128; k *= 2) {
    const hedge::Plan plan = hedge::Planner().Solve(EvenlySpaced(k));
    CAPTURE(k);
    CHECK(plan.evaluation.expected_reward >= previous - 1e-9);
    CHECK(hedge::IsDrivable(plan.scenario, plan.tree, plan.policy, nullptr));
    previous = plan.evaluation.expected_reward;
  }
  // Inserting one checkpoint anywhere, in random two-robot scenarios.
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int trial = 0; trial < 6; ++trial) {
    hedge::Scenario s = RandomScenarioWithRate(rng, 2, 2 + trial % 2, 2, 0.25);
    const double before = hedge::Planner().Solve(s).evaluation.expected_reward;
    const double t = s.checkpoints.back() * unit(rng);
    s.checkpoints.insert(std::upper_bound(s.checkpoints.begin(), s.checkpoints.end(), t), t);
    CAPTURE(trial);
    CHECK(hedge::Planner().Solve(s).evaluation.expected_reward >= before - 1e-9);
  }
}

TEST_CASE("Planner: the plan does not depend on the number of threads") {
  std::mt19937 rng(17);
  const hedge::Scenario s = RandomScenarioWithRate(rng, 3, 3, 2, 0.2);
  hedge::Planner::Options one;
  one.num_threads = 1;
  const hedge::Plan a = hedge::Planner(one).Solve(s);
  const hedge::Plan b = hedge::Planner().Solve(s);
  CHECK(a.evaluation.expected_reward == b.evaluation.expected_reward);
  CHECK(a.policy.waypoints == b.policy.waypoints);
}

TEST_CASE("Planner: a time limit stops the search with a drivable plan and says so") {
  const hedge::Scenario s =
      hedge::LoadScenarioFile(std::string(HEDGE_SCENARIO_DIR) + "/four_robots.yaml");
  hedge::Planner::Options options;
  options.max_seconds = 1e-6;
  const hedge::Plan plan = hedge::Planner(options).Solve(s);
  CHECK(plan.summary.termination == hedge::PlanTermination::kTimeLimit);
  CHECK(plan.summary.message.find("max_seconds") != std::string::npos);
  CHECK_FALSE(plan.is_success());
  CHECK(hedge::IsDrivable(s, plan.tree, plan.policy, nullptr));
  CHECK(plan.evaluation.expected_reward ==
        hedge::Evaluate(s, plan.tree, plan.policy).expected_reward);
  CHECK(std::isfinite(plan.evaluation.expected_reward));
}

// Two robots, three destinations: at k = 4 the best plan sends r0 -> d2 and r1 -> d1; with
// more news r0 -> d0 and r1 -> d2 wins (found by an independent SLSQP formulation,
// bench/scipy_reference.py). Past four checkpoints the planner starts from coarser plans,
// and must still try the assignment the coarse level did not pick.
hedge::Scenario AssignmentChangesWithNews(int k) {
  hedge::Scenario s;
  s.name = "assignment-changes-with-news";
  for (int j = 1; j <= k; ++j) s.checkpoints.push_back(7.5782 * j / k);
  s.robots = {{"r0", {-9.0670, 8.1817}, 1.0, 0.11605}, {"r1", {-5.0286, 9.1250}, 0.7, 0.23548}};
  s.destinations = {{"d0", {-11.0643, -3.6384}, 8.3202},
                    {"d1", {4.2690, -5.9157}, 11.2114},
                    {"d2", {10.5202, -3.8464}, 21.2317}};
  return s;
}

TEST_CASE("Planner: two robots past the enumerated sizes still reach the best final assignment") {
  // k = 7: each robot has 3^7 = 2,187 lone-survivor choice combinations, within
  // max_enumerated_choices, so without the coarse start every combination is solved exactly
  // from every straight-line start: a reference by exhaustion.
  const hedge::Scenario s7 = AssignmentChangesWithNews(7);
  hedge::Planner::Options exhaustive;
  exhaustive.coarse_to_fine_checkpoints = 7;
  const double reference = hedge::Planner(exhaustive).Solve(s7).evaluation.expected_reward;
  CHECK(hedge::Planner().Solve(s7).evaluation.expected_reward >= reference - 1e-9);
  // k = 16: the straight-line starts alternated on the fine tree directly.
  const hedge::Scenario s16 = AssignmentChangesWithNews(16);
  hedge::Planner::Options direct;
  direct.coarse_to_fine_checkpoints = 16;
  const double direct_value = hedge::Planner(direct).Solve(s16).evaluation.expected_reward;
  CHECK(hedge::Planner().Solve(s16).evaluation.expected_reward >= direct_value - 1e-9);
}

TEST_CASE("Planner: a robot arriving exactly at a checkpoint at full speed reports there") {
  // Each robot is 10 from its own destination, speed 1, checkpoints every 5: driving straight
  // it arrives at tau_2 = 10 exactly and counts with P(alive at 10) = 0.5^2. No plan does
  // better (it cannot arrive earlier, nor report before tau_2), so the optimum is
  // 2 * 0.25 * (20 - 10) = 5. A plan a hair short of the circle would report at tau_3.
  hedge::Scenario s;
  s.checkpoints = {5.0, 10.0, 15.0};
  const double rate = std::log(2.0) / 5.0;
  s.robots = {{"r1", {0.0, 0.0}, 1.0, rate}, {"r2", {0.0, 20.0}, 1.0, rate}};
  s.destinations = {{"d1", {10.0, 0.0}, 20.0}, {"d2", {10.0, 20.0}, 20.0}};
  CHECK(hedge::Planner().Solve(s).evaluation.expected_reward == doctest::Approx(5.0).epsilon(1e-9));
}

TEST_CASE("Planner: two robots at k = 5 try the straight starts, not only the coarser plan") {
  // Found by a random sweep against SciPy SLSQP (bench/scipy_reference.py, 12 starts): r2's
  // better plan bends toward d1 as a lone survivor from tau_2 on, which no k = 3 plan does,
  // so following the coarser plans alone stopped 3.2e-3 short.
  hedge::Scenario s;
  s.time_cost = 1.867;
  for (int j = 1; j <= 5; ++j) s.checkpoints.push_back(6.583 * j / 5);
  s.robots = {{"r1", {16.1, 16.491}, 0.94, 0.2127}, {"r2", {21.018, 28.788}, 0.677, 0.2946}};
  s.destinations = {{"d1", {12.253, 24.653}, 8.791}, {"d2", {7.674, 29.936}, 18.459}};
  // Reference: no coarse start, so every straight start with every combination of lone
  // choices (2^5 per robot) solved exactly.
  hedge::Planner::Options exhaustive;
  exhaustive.coarse_to_fine_checkpoints = 5;
  const double reference = hedge::Planner(exhaustive).Solve(s).evaluation.expected_reward;
  CHECK(hedge::Planner().Solve(s).evaluation.expected_reward >= reference - 1e-9);
}

namespace {

// A random two-robot scenario as issue 12 asks for: 2-4 destinations, random speeds, failure
// rates, rewards, time cost and horizon; with `reachable` some destinations may be reached
// before the last checkpoint (finish orders), else none can.
hedge::Scenario RandomTwoRobots(std::mt19937& rng, int k, bool reachable) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto uniform = [&](double lo, double hi) { return lo + (hi - lo) * unit(rng); };
  hedge::Scenario s;
  s.time_cost = uniform(0.3, 2.0);
  const double horizon = uniform(2.0, 12.0);
  for (int j = 1; j <= k; ++j)
    s.checkpoints.push_back(horizon * (j - 0.5 * (j < k) * unit(rng)) / k);
  std::sort(s.checkpoints.begin(), s.checkpoints.end());
  for (int i = 0; i < 2; ++i) {
    hedge::Robot r;
    r.name = "r" + std::to_string(i + 1);
    r.speed = uniform(0.5, 2.0);
    r.failure_rate = -std::log(uniform(0.2, 0.95)) / horizon;
    s.robots.push_back(r);
  }
  const int m = 2 + static_cast<int>(unit(rng) * 3);
  for (int d = 0; d < m; ++d)
    s.destinations.push_back({"d" + std::to_string(d + 1), {}, uniform(5.0, 25.0)});
  for (int attempt = 0;; ++attempt) {
    for (hedge::Robot& r : s.robots) r.start = Eigen::Vector2d(uniform(-8, 8), uniform(6, 16));
    for (hedge::Destination& d : s.destinations)
      d.position = Eigen::Vector2d(uniform(-14, 14), uniform(-4, 4));
    bool far = true;
    for (const hedge::Robot& r : s.robots) {
      for (const hedge::Destination& d : s.destinations)
        far = far && (d.position - r.start).norm() > r.speed * horizon;
    }
    if (reachable || far || attempt > 1000) break;
  }
  return s;
}

// The old exhaustive search over every combination of lone-survivor choices (in every start),
// kept as the oracle the bounded search is compared against.
hedge::Planner::Options Exhaustive() {
  hedge::Planner::Options options;
  options.max_enumerated_choices = 4096;
  options.max_lone_search_outcomes = 0;
  return options;
}

}  // namespace

// The comparison of issue 12 on a sample (HEDGE_LONE_SAMPLES=1000 HEDGE_LONE_MAX_K=6 for the
// full one in docs/benchmarks.md): the bounded search over lone-survivor choices is at least as
// good as trying every combination, to the solves' tolerance. HEDGE_LONE_FIRST=t starts the
// comparison at sample t (the earlier ones are drawn, not planned), to look at one again.
TEST_CASE("Planner: the bounded lone-survivor search reaches the exhaustive plans (two robots)") {
  const int samples = hedge::test::EnvironmentCount("HEDGE_LONE_SAMPLES", 24);
  const int max_k = hedge::test::EnvironmentCount("HEDGE_LONE_MAX_K", 6);
  const int first = hedge::test::EnvironmentCount("HEDGE_LONE_FIRST", 0);
  std::mt19937 rng(1212);
  double worst = -INFINITY, bounded_seconds = 0.0, exhaustive_seconds = 0.0;
  int better = 0;
  std::string worst_case;
  for (int t = 0; t < samples; ++t) {
    const int k = 1 + static_cast<int>(rng() % max_k);
    const hedge::Scenario s = RandomTwoRobots(rng, k, t % 2 == 0);
    if (t < first) continue;
    CAPTURE(t);
    CAPTURE(k);
    INFO(hedge::test::ScenarioYaml(s));
    const hedge::Plan bounded = hedge::Planner().Solve(s);
    const hedge::Plan exhaustive = hedge::Planner(Exhaustive()).Solve(s);
    bounded_seconds += bounded.summary.total_seconds;
    exhaustive_seconds += exhaustive.summary.total_seconds;
    const double loss = exhaustive.evaluation.expected_reward - bounded.evaluation.expected_reward;
    const double scale = std::max(1.0, std::abs(exhaustive.evaluation.expected_reward));
    CHECK(loss <= 1e-9 * scale);
    if (loss / scale > worst) {
      worst = loss / scale;
      worst_case = fmt::format("sample {} (k = {}, m = {})", t, k, s.num_destinations());
    }
    if (loss < -1e-9 * scale) ++better;
  }
  MESSAGE(
      fmt::format("{} samples, k <= {}: worst relative loss {:.3g} at {}; bounded better on {}; "
                  "seconds bounded {:.3f}, exhaustive {:.3f}",
                  samples, max_k, worst, worst_case, better, bounded_seconds, exhaustive_seconds));
}

// Issue 12's other cost: the finish-order search ran from every start (each trial alternating
// the whole tree) and cost up to 2.7 s at k = 40. It now runs from the best few distinct
// plans, with looser trial solves; the plans must stay those of the search from every start.
TEST_CASE("Planner: the finish-order search from the best starts reaches the every-start plans") {
  const int samples = hedge::test::EnvironmentCount("HEDGE_FINISH_SAMPLES", 16);
  std::mt19937 rng(1515);
  hedge::Planner::Options every;
  every.max_finish_search_starts = 1000;
  int fewer_solves = 0;
  for (int t = 0; t < samples; ++t) {
    const int k = 1 + static_cast<int>(rng() % 8);
    const hedge::Scenario s = RandomTwoRobots(rng, k, /*reachable=*/true);
    CAPTURE(t);
    CAPTURE(k);
    const hedge::Plan best = hedge::Planner().Solve(s);
    const hedge::Plan all = hedge::Planner(every).Solve(s);
    const double scale = std::max(1.0, std::abs(all.evaluation.expected_reward));
    CHECK(best.evaluation.expected_reward >= all.evaluation.expected_reward - 1e-9 * scale);
    fewer_solves += best.summary.num_continuous_solves < all.summary.num_continuous_solves;
  }
  // Not vacuous: on some samples (those with more starts than the search runs from, i.e. three
  // or four destinations) the two searches differ.
  CHECK(fewer_solves > 0);
  MESSAGE(fmt::format("{} of {} samples took fewer solves", fewer_solves, samples));
}

// A cliff shows as a count long before it shows as a time: at k = 12 the exhaustive search
// solved 49,152 continuous problems (2^12 per robot and round of each start). The bounded
// search costs m + J m (m - 1) + 2 L (m - 1) = 2 + 24 + 24 solves per robot and round, once;
// the starts (3 here) alternate without it.
TEST_CASE(
    "Planner: two robots at k = 12 (Fig. 14 robots, horizon 10) take a bounded number of solves") {
  hedge::Scenario s = hedge::test::LoadShipped("thesis_fig14.yaml");
  s.checkpoints.clear();
  for (int j = 1; j <= 12; ++j) s.checkpoints.push_back(10.0 * j / 12);
  s.robots[0].failure_rate = -std::log(0.5) / 10.0;
  s.robots[1].failure_rate = -std::log(0.3) / 10.0;
  const hedge::Plan plan = hedge::Planner().Solve(s);
  CHECK(plan.summary.termination == hedge::PlanTermination::kConverged);
  CHECK(plan.summary.num_continuous_solves < 49152 / 10);
  // Deterministic: the same count again (so the bound above is a count, not a time).
  CHECK(hedge::Planner().Solve(s).summary.num_continuous_solves ==
        plan.summary.num_continuous_solves);
  MESSAGE("continuous solves at k = 12: " << plan.summary.num_continuous_solves);
  // And it is the exhaustive plan, to the solves' tolerance.
  hedge::Planner::Options old = Exhaustive();
  old.max_seconds = 0.0;
  if (hedge::test::EnvironmentCount("HEDGE_SLOW_TESTS", 0)) {
    CHECK(plan.evaluation.expected_reward >=
          hedge::Planner(old).Solve(s).evaluation.expected_reward - 1e-12);
  }
}

// Figure 14's r2 is exactly 10 from d2 at speed 1, and horizon 10 ends at tau_k = 10: it can
// only arrive at the last checkpoint, where the final assignment (with tau_k's news) does at
// least as well as any finish order. So past 64 checkpoints the coarse levels give the starts,
// as with no finish at all, and the plan must be at least the one of the straight starts and
// the finish-order search (coarse_to_fine_checkpoints past k turns the coarse levels off).
TEST_CASE("Planner: robots that can only arrive at tau_k plan from the coarse levels past k = 64") {
  hedge::Scenario s = hedge::test::LoadShipped("thesis_fig14.yaml");
  s.checkpoints.clear();
  const int k = 100;
  for (int j = 1; j <= k; ++j) s.checkpoints.push_back(10.0 * j / k);
  s.robots[0].failure_rate = -std::log(0.5) / 10.0;
  s.robots[1].failure_rate = -std::log(0.3) / 10.0;
  REQUIRE((s.destinations[1].position - s.robots[1].start).norm() / s.robots[1].speed == 10.0);
  hedge::Planner::Options direct;
  direct.coarse_to_fine_checkpoints = k;
  const hedge::Plan reference = hedge::Planner(direct).Solve(s);
  const hedge::Plan plan = hedge::Planner().Solve(s);
  CHECK(plan.evaluation.expected_reward >= reference.evaluation.expected_reward - 1e-12);
  // The fine level refines the coarse plans: fewer solves than the direct search (a count).
  CHECK(plan.summary.num_continuous_solves < reference.summary.num_continuous_solves);
  MESSAGE(fmt::format("k = {}: {} solves from the coarse levels, {} direct", k,
                      plan.summary.num_continuous_solves, reference.summary.num_continuous_solves));
  // One step closer, so that r2 can finish before tau_k: then the direct search is the plan.
  s.robots[1].start.y() -= 1e-6;
  const hedge::Plan early = hedge::Planner().Solve(s);
  CHECK(early.summary.num_continuous_solves ==
        hedge::Planner(direct).Solve(s).summary.num_continuous_solves);
}

TEST_CASE("Planner: a stop condition cancelled from another thread ends the search, drivable") {
  // The old exhaustive search at k = 12 needs 49,152 continuous solves; cancelled after a
  // moment it must stop far short of them.
  hedge::Scenario s = hedge::test::LoadShipped("thesis_fig14.yaml");
  s.checkpoints.clear();
  for (int j = 1; j <= 12; ++j) s.checkpoints.push_back(10.0 * j / 12);
  hedge::Planner::Options options = Exhaustive();
  options.max_seconds = 0.0;
  hedge::CancellationToken token;
  std::thread canceller([token] {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    token.Cancel();
  });
  const hedge::Plan plan =
      hedge::Planner(options).Solve(s, hedge::StopCondition().WithToken(token));
  canceller.join();
  CHECK(plan.summary.termination == hedge::PlanTermination::kCancelled);
  CHECK_FALSE(plan.is_success());
  CHECK(plan.summary.message.find("cancelled") != std::string::npos);
  CHECK(plan.summary.num_continuous_solves < 49152);
  CHECK(hedge::IsDrivable(s, plan.tree, plan.policy, nullptr));
  CHECK(plan.evaluation.expected_reward ==
        hedge::Evaluate(s, plan.tree, plan.policy).expected_reward);
}

TEST_CASE("Planner: a deadline in the stop condition is a time limit like max_seconds") {
  const hedge::Scenario s = hedge::test::LoadShipped("four_robots.yaml");
  const hedge::Plan plan = hedge::Planner().Solve(s, hedge::StopCondition::AfterSeconds(1e-6));
  CHECK(plan.summary.termination == hedge::PlanTermination::kTimeLimit);
  CHECK(hedge::IsDrivable(s, plan.tree, plan.policy, nullptr));
  CHECK(hedge::ParsePlanTermination("cancelled") == hedge::PlanTermination::kCancelled);
}

TEST_CASE("Planner: the progress callback hears every start and stage, one call at a time") {
  const hedge::Scenario s = hedge::test::LoadShipped("three_robots.yaml");
  std::vector<std::string> stages;
  int starts_done = 0, starts_total = 0, in_callback = 0, overlapping = 0;
  double best = -INFINITY;
  hedge::Planner::Options options;
  options.num_threads = 2;
  const hedge::Plan plan =
      hedge::Planner(options).Solve(s, {}, [&](const hedge::Planner::Progress& p) {
        overlapping += ++in_callback > 1;
        if (stages.empty() || stages.back() != p.stage) stages.emplace_back(p.stage);
        if (p.stage == "starts") {
          starts_done = p.done;
          starts_total = p.total;
        }
        CHECK(p.best_expected_reward >= best);  // the best so far never goes down
        best = p.best_expected_reward;
        --in_callback;
      });
  CHECK(overlapping == 0);
  CHECK(starts_total == plan.summary.num_starts);
  CHECK(starts_done == plan.summary.num_starts);
  REQUIRE(!stages.empty());
  CHECK(stages.front() == "starts");
  // Three robots: the lone-survivor search and the subtree searches follow the starts.
  CHECK(std::find(stages.begin(), stages.end(), "subtrees") != stages.end());
  // The plan is at least the best value reported along the way.
  CHECK(plan.evaluation.expected_reward >= best - 1e-12 * std::max(1.0, std::abs(best)));
}

// Screened starts (Options::max_refined_starts): the starts ranked by their first round, the
// best few alternated to the end. On these missions the plan must be the one every start's
// full alternation gives (the oracle), for fewer solves; with one checkpoint nothing is
// screened.
TEST_CASE("Planner: screened starts reach the plans of every start's full alternation") {
  std::mt19937 rng(2216);
  hedge::Planner::Options every;
  every.max_refined_starts = 0;
  int screened = 0;
  for (int serial = 0; serial < 6; ++serial) {
    const int k = 1 + serial % 3;
    const hedge::Scenario s = hedge::test::RandomScenario(rng, 4, 4, k, serial);
    CAPTURE(serial);
    CAPTURE(k);
    const hedge::Plan plan = hedge::Planner().Solve(s);
    const hedge::Plan all = hedge::Planner(every).Solve(s);
    const double scale = std::max(1.0, std::abs(all.evaluation.expected_reward));
    CHECK(plan.evaluation.expected_reward >= all.evaluation.expected_reward - 1e-9 * scale);
    if (plan.summary.num_starts > hedge::Planner::Options{}.max_refined_starts && k >= 2) {
      ++screened;
      CHECK(plan.summary.num_continuous_solves < all.summary.num_continuous_solves);
      CHECK(plan.summary.message.find("ranked by their first alternation round") !=
            std::string::npos);
    } else {
      CHECK(plan.summary.num_continuous_solves == all.summary.num_continuous_solves);
    }
  }
  CHECK(screened >= 3);
  every.max_refined_starts = -1;
  CHECK_THROWS_WITH_AS(hedge::Planner{every}, doctest::Contains("max_refined_starts = -1"),
                       std::invalid_argument);
}

// The approximate method (docs/model.md "The approximate method"): orders a robot can drive,
// deterministic, exact where the whole remaining team is one group, the plain assignment
// without failures, and (20 random missions) close to the exact plan and never below reactive.
// The 200-mission study of docs/benchmarks.md is the opt-in case at the end:
//   build/tests/approximate_test -tc='study*' --no-skip
#include "hedge/approximate.h"

#include <doctest/doctest.h>
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "hedge/baselines.h"
#include "hedge/evaluate.h"
#include "hedge/mission.h"
#include "hedge/planner.h"
#include "test_support.h"

namespace {

using hedge::test::Describe;
using hedge::test::LoadShipped;

// Random missions with 2..max_robots robots and destinations and 1..max_k checkpoints: every
// third with destinations within reach (early finishes), every other with robots_may_idle.
hedge::Scenario StudyMission(std::mt19937& rng, int serial, int max_robots, int max_k,
                             bool within_reach = true) {
  std::uniform_int_distribution<int> robots(2, max_robots), checkpoints(1, max_k);
  const int n = robots(rng), m = robots(rng), k = checkpoints(rng);
  hedge::Scenario s;
  if (within_reach && serial % 3 == 0) {
    // Robots among the destinations: many within reach before tau_k (early finishes).
    hedge::test::RandomScenarioStyle style;
    style.min_horizon = 4.0;
    style.max_horizon = 10.0;
    style.start_low = -3.0;
    style.start_high = 5.0;
    style.reach_margin = 0.0;
    s = hedge::test::RandomScenario(rng, n, m, k, serial, style);
    s.name = "within-reach-" + std::to_string(serial);
  } else {
    s = hedge::test::RandomScenario(rng, n, m, k, serial);
  }
  s.robots_may_idle = serial % 2 == 1;
  return s;
}

hedge::Planner::Options ExactOptions() {
  hedge::Planner::Options options;
  options.num_threads = 1;
  options.max_solve_seconds = 0.0;
  return options;
}

// Every alive robot's order is drivable from its position before the next checkpoint, and no
// two robots finish at the same destination.
void CheckDrivable(const hedge::Scenario& s, const hedge::MissionState& state,
                   const hedge::Orders& orders) {
  REQUIRE(orders.orders.size() == static_cast<std::size_t>(s.num_robots()));
  const double interval =
      s.CheckpointTime(state.checkpoint + 1) - s.CheckpointTime(state.checkpoint);
  std::vector<int> finishes;
  for (int r : state.alive) {
    const hedge::Order& order = orders.orders[r];
    const double reach = s.robots[r].speed * interval * (1 + 1e-12) + 1e-9;
    CAPTURE(r);
    if (order.kind == hedge::OrderKind::kWaypoint) {
      CHECK((order.position - state.positions[r]).norm() <= reach);
    } else if (order.kind == hedge::OrderKind::kFinish) {
      CHECK((s.destinations[order.destination].position - state.positions[r]).norm() <= reach);
      finishes.push_back(order.destination);
    } else {
      CHECK(order.kind != hedge::OrderKind::kDestination);  // not at a decision state
    }
  }
  std::sort(finishes.begin(), finishes.end());
  CHECK(std::adjacent_find(finishes.begin(), finishes.end()) == finishes.end());
}

}  // namespace

TEST_CASE("ApproximatePolicy::Options and PlanMethod: defaults valid, bad values named") {
  std::string why;
  CHECK(hedge::ApproximatePolicy::Options{}.IsValid(&why));
  hedge::ApproximatePolicy::Options options;
  options.max_group_size = 0;
  options.max_spare_destinations = -1;
  CHECK_FALSE(options.IsValid(&why));
  CHECK(why == "max_group_size = 0: must be >= 1\nmax_spare_destinations = -1: must be >= 0");
  CHECK_THROWS_WITH_AS(hedge::ApproximatePolicy(LoadShipped("thesis_exp1.yaml"), options),
                       doctest::Contains("max_group_size = 0"), std::invalid_argument);
  for (auto method :
       {hedge::PlanMethod::kExact, hedge::PlanMethod::kApproximate, hedge::PlanMethod::kAuto}) {
    CHECK(hedge::ParsePlanMethod(hedge::ToString(method)) == method);
  }
  CHECK_THROWS_WITH_AS(hedge::ParsePlanMethod("greedy"),
                       "unknown method 'greedy' (expected exact, approximate or auto)",
                       std::invalid_argument);
}

TEST_CASE("ApproximatePlan: two robots are one group, so the approximate plan is the exact one") {
  for (const char* file : {"thesis_exp1.yaml", "thesis_exp2.yaml", "thesis_exp3.yaml"}) {
    CAPTURE(file);
    const hedge::Scenario s = LoadShipped(file);
    const double exact = hedge::Planner(ExactOptions()).Solve(s).evaluation.expected_reward;
    const hedge::Plan approximate = hedge::ApproximatePlan(s);
    // Re-planning a subtree from its state is worth at least the plan's subtree (principle of
    // optimality), up to the planner's local search.
    CHECK(approximate.evaluation.expected_reward == doctest::Approx(exact).epsilon(1e-6));
    CHECK(approximate.summary.message.find("approximate") != std::string::npos);
  }
}

TEST_CASE("ApproximatePlan without failures earns the plain optimal assignment") {
  std::mt19937 rng(23);
  for (int serial = 0; serial < 6; ++serial) {
    hedge::Scenario s =
        hedge::test::RandomScenario(rng, 3 + serial % 3, 2 + serial % 5, 1 + serial % 3, serial);
    for (hedge::Robot& r : s.robots) r.failure_rate = 0.0;
    CAPTURE(Describe(s));
    CHECK(hedge::ApproximatePlan(s).evaluation.expected_reward ==
          doctest::Approx(hedge::test::BruteForceAssignment(s)).epsilon(1e-9));
  }
}

TEST_CASE(
    "ApproximatePolicy: 40 robots, drivable deterministic orders along the all-alive "
    "branch") {
  std::mt19937 rng(41);
  hedge::Scenario s = hedge::test::RandomScenarioWithRate(rng, 40, 40, 3, 0.1);
  s.name = "forty";
  const hedge::ApproximatePolicy policy(s);
  const hedge::MissionState start = hedge::InitialState(s);
  const hedge::Orders first = policy.Next(start);
  CHECK(first.method == "approximate");
  CHECK(first.checkpoint == 0);
  CheckDrivable(s, start, first);
  // Pairs at most, covering every robot once.
  const std::vector<std::vector<int>> groups = policy.Groups(start);
  std::vector<int> covered;
  for (const auto& g : groups) {
    CHECK(g.size() <= 2);
    covered.insert(covered.end(), g.begin(), g.end());
  }
  std::sort(covered.begin(), covered.end());
  CHECK(covered == start.alive);
  const hedge::Orders again = policy.Next(start);
  for (int r = 0; r < s.num_robots(); ++r) {
    CHECK(again.orders[r].kind == first.orders[r].kind);
    CHECK(again.orders[r].position == first.orders[r].position);
    CHECK(again.orders[r].destination == first.orders[r].destination);
  }
  CHECK(again.expected_reward == first.expected_reward);

  const std::vector<hedge::Orders> branch = hedge::AllAliveBranch(policy);
  REQUIRE(!branch.empty());
  CHECK(branch.size() <= 4);
  for (std::size_t j = 0; j < branch.size(); ++j)
    CHECK(branch[j].checkpoint == static_cast<int>(j));
  // At tau_k the routes are fixed: destinations, distinct.
  if (branch.back().checkpoint == 3) {
    std::vector<int> taken;
    for (const hedge::Order& o : branch.back().orders) {
      CHECK(o.kind != hedge::OrderKind::kWaypoint);
      if (o.kind == hedge::OrderKind::kDestination) taken.push_back(o.destination);
    }
    std::sort(taken.begin(), taken.end());
    CHECK(std::adjacent_find(taken.begin(), taken.end()) == taken.end());
  }
}

TEST_CASE(
    "ChooseMethod: exact when the tree and the time fit, else approximate, with the "
    "reason") {
  hedge::Planner::Options options;
  const hedge::Scenario small = LoadShipped("three_robots.yaml");
  CHECK(hedge::ChooseMethod(small, hedge::PlanMethod::kAuto, options).method ==
        hedge::PlanMethod::kExact);
  CHECK(hedge::ChooseMethod(small, hedge::PlanMethod::kApproximate, options).method ==
        hedge::PlanMethod::kApproximate);
  std::mt19937 rng(2);
  const hedge::Scenario twelve = hedge::test::RandomScenarioWithRate(rng, 12, 12, 1, 0.1);
  // 12 x 1 is estimated at about 1.3 s (src/planner/estimate.cc): with the 2.5x margin it does
  // not fit 2 s.
  options.max_solve_seconds = 2;
  const hedge::MethodChoice choice = hedge::ChooseMethod(twelve, hedge::PlanMethod::kAuto, options);
  CHECK(choice.method == hedge::PlanMethod::kApproximate);
  CHECK(choice.reason.find("--max-seconds 2") != std::string::npos);
  const hedge::Scenario forty = hedge::test::RandomScenarioWithRate(rng, 40, 40, 3, 0.1);
  const hedge::MethodChoice big = hedge::ChooseMethod(forty, hedge::PlanMethod::kAuto, options);
  CHECK(big.method == hedge::PlanMethod::kApproximate);
  CHECK(big.reason.find("32") != std::string::npos);
  // An explicit exact is returned as asked (the planner then refuses the tree itself).
  CHECK(hedge::ChooseMethod(forty, hedge::PlanMethod::kExact, options).method ==
        hedge::PlanMethod::kExact);
}

namespace {

struct Comparison {
  double exact = 0, approximate = 0, reactive = 0;
  bool early_finishes = false;  // in the approximate plan
  double Loss() const { return (exact - approximate) / std::max(std::abs(exact), 1e-9); }
};

Comparison Compare(const hedge::Scenario& s) {
  Comparison c;
  c.exact = hedge::Planner(ExactOptions()).Solve(s).evaluation.expected_reward;
  const hedge::Plan approximate = hedge::ApproximatePlan(s);
  c.approximate = approximate.evaluation.expected_reward;
  c.early_finishes = !approximate.evaluation.finishes.empty();
  const hedge::PolicyTree reactive = hedge::ReactivePolicy(s);
  c.reactive = hedge::Evaluate(s, reactive.tree, reactive.policy).expected_reward;
  return c;
}

}  // namespace

TEST_CASE(
    "ApproximatePlan on 20 random missions (2-4 robots): never below reactive, exact for teams "
    "of up to three") {
  // Issue 19's targets (mean loss <= 1%, worst <= 3%) are NOT met: on these 20 missions one
  // four-robot mission loses 19.8% and the mean is 1.03% (the 200-mission study in
  // docs/benchmarks.md has the distribution). What the method does guarantee is asserted.
  std::mt19937 rng(2019);
  int idle = 0, small = 0;
  for (int serial = 0; serial < 20; ++serial) {
    const hedge::Scenario s = StudyMission(rng, serial, 4, 2, /*within_reach=*/false);
    CAPTURE(Describe(s));
    const Comparison c = Compare(s);
    CAPTURE(c.exact);
    CAPTURE(c.approximate);
    CAPTURE(c.reactive);
    CHECK(c.approximate >= c.reactive - 1e-9 * (1 + std::abs(c.reactive)));
    // Up to three robots the whole remaining team is planned exactly at every state:
    // re-planning a subtree is worth at least the plan's subtree.
    if (s.num_robots() <= 3) {
      CHECK(c.Loss() <= 1e-6);
      ++small;
    }
    idle += s.robots_may_idle ? 1 : 0;
  }
  CHECK(idle == 10);
  CHECK(small >= 5);
}

TEST_CASE("study: approximate against exact and reactive on 200 random missions" *
          doctest::skip()) {
  std::mt19937 rng(19);
  std::vector<double> losses, over_reactive;
  int below_reactive = 0, with_finishes = 0, idle = 0;
  double exact_seconds = 0, approximate_seconds = 0;
  for (int serial = 0; serial < 200; ++serial) {
    const hedge::Scenario s = StudyMission(rng, serial, 6, 3);
    const auto t0 = std::chrono::steady_clock::now();
    const hedge::Plan exact = hedge::Planner(ExactOptions()).Solve(s);
    const auto t1 = std::chrono::steady_clock::now();
    const hedge::Plan approximate = hedge::ApproximatePlan(s);
    const auto t2 = std::chrono::steady_clock::now();
    exact_seconds += std::chrono::duration<double>(t1 - t0).count();
    approximate_seconds += std::chrono::duration<double>(t2 - t1).count();
    const hedge::PolicyTree reactive_tree = hedge::ReactivePolicy(s);
    const double reactive =
        hedge::Evaluate(s, reactive_tree.tree, reactive_tree.policy).expected_reward;
    const Comparison c{exact.evaluation.expected_reward, approximate.evaluation.expected_reward,
                       reactive};
    losses.push_back(c.Loss());
    over_reactive.push_back(c.approximate - c.reactive);
    if (c.approximate < c.reactive - 1e-9 * (1 + std::abs(c.reactive))) ++below_reactive;
    with_finishes +=
        exact.evaluation.finishes.empty() && approximate.evaluation.finishes.empty() ? 0 : 1;
    idle += s.robots_may_idle ? 1 : 0;
    fmt::print(
        "{:3} n={} m={} k={} idle={} exact={:.6f} approximate={:.6f} reactive={:.6f} "
        "loss={:.4f}%\n",
        serial, s.num_robots(), s.num_destinations(), s.num_checkpoints(), s.robots_may_idle,
        c.exact, c.approximate, c.reactive, 100 * c.Loss());
    std::fflush(stdout);
  }
  std::vector<double> sorted = losses;
  std::sort(sorted.begin(), sorted.end());
  double mean = 0;
  for (double l : losses) mean += l;
  mean /= losses.size();
  const auto at = [&](double q) {
    return sorted[static_cast<std::size_t>(q * (sorted.size() - 1))];
  };
  fmt::print("missions {} (with early finishes in a plan: {}, robots_may_idle: {})\n",
             losses.size(), with_finishes, idle);
  fmt::print(
      "loss vs exact: mean {:.4f}%  median {:.4f}%  p90 {:.4f}%  worst {:.4f}%  best {:.4f}%\n",
      100 * mean, 100 * at(0.5), 100 * at(0.9), 100 * sorted.back(), 100 * sorted.front());
  fmt::print("below reactive: {}   seconds: exact {:.1f}, approximate {:.1f}\n", below_reactive,
             exact_seconds, approximate_seconds);
}

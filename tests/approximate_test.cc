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
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "hedge/baselines.h"
#include "hedge/bound.h"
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
    s = hedge::test::RandomScenario(rng, n, m, k, serial, hedge::test::WithinReachStyle());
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
  options.max_seconds = 0.0;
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
  // auto allows the estimate a 2.5x margin: a limit of twice the estimate does not fit, three
  // times does.
  const double estimate = hedge::Planner(options).Estimate(twelve).seconds;
  options.max_seconds = 3 * estimate;
  CHECK(hedge::ChooseMethod(twelve, hedge::PlanMethod::kAuto, options).method ==
        hedge::PlanMethod::kExact);
  options.max_seconds = 2 * estimate;
  const hedge::MethodChoice choice = hedge::ChooseMethod(twelve, hedge::PlanMethod::kAuto, options);
  CHECK(choice.method == hedge::PlanMethod::kApproximate);
  CHECK(choice.reason.find(fmt::format("--max-seconds {:g}", options.max_seconds)) !=
        std::string::npos);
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
    "ApproximatePlan on 20 random missions (2-5 robots): within issue 19's 1% mean and 3% worst "
    "loss of the exact plan, never below reactive, exact for teams of up to three") {
  // The exact plan (the multi-start planner) is the reference; the 200-mission study of
  // docs/benchmarks.md has the distribution on 2-6 robots.
  std::mt19937 rng(2019);
  int idle = 0, small = 0, large = 0;
  double total_loss = 0.0, worst = 0.0;
  for (int serial = 0; serial < 20; ++serial) {
    const hedge::Scenario s = StudyMission(rng, serial, 5, 2, /*within_reach=*/serial % 2 == 0);
    CAPTURE(Describe(s));
    const Comparison c = Compare(s);
    CAPTURE(c.exact);
    CAPTURE(c.approximate);
    CAPTURE(c.reactive);
    // A rollout of reactive (every candidate scored by "it, then reactive", reactive's own
    // decision among them) is never worth less than reactive.
    CHECK(c.approximate >= c.reactive - 1e-9 * (1 + std::abs(c.reactive)));
    // Up to three robots the whole remaining team is planned exactly at every state:
    // re-planning a subtree is worth at least the plan's subtree.
    if (s.num_robots() <= 3) {
      CHECK(c.Loss() <= 1e-6);
      ++small;
    } else {
      ++large;
    }
    CHECK(c.Loss() <= 0.03);
    total_loss += c.Loss();
    worst = std::max(worst, c.Loss());
    idle += s.robots_may_idle ? 1 : 0;
  }
  CHECK(total_loss / 20 <= 0.01);
  MESSAGE("mean loss " << 100 * total_loss / 20 << "%, worst " << 100 * worst << "%");
  CHECK(idle == 10);
  CHECK(small >= 5);
  CHECK(large >= 5);
}

TEST_CASE("ApproximatePolicy: remembered group plans change no order, and are reused") {
  std::mt19937 rng(77);
  hedge::Scenario s = StudyMission(rng, 3, 5, 2);
  s = hedge::test::RandomScenario(rng, 5, 5, 2, 3);
  hedge::ApproximatePolicy::Options fresh;
  fresh.max_cached_group_plans = 0;
  const hedge::Plan remembered = hedge::ApproximatePlan(s);
  const hedge::Plan planned = hedge::ApproximatePlan(s, fresh);
  REQUIRE(remembered.tree.num_nodes() == planned.tree.num_nodes());
  CHECK(remembered.policy.waypoints == planned.policy.waypoints);
  CHECK(remembered.evaluation.expected_reward == planned.evaluation.expected_reward);
  // The same group (its robots where they stand, the same destinations and checkpoints) recurs
  // across the states of one tree: a death in one group leaves the others as they were.
  // Decisions not remembered, so that Next decides again and the group memory alone answers.
  fresh.max_cached_decisions = 0;
  hedge::ApproximatePolicy::Options groups_only;
  groups_only.max_cached_decisions = 0;
  const hedge::ApproximatePolicy with_cache(s, groups_only), without_cache(s, fresh);
  const hedge::MissionState start = hedge::InitialState(s);
  with_cache.Next(start);
  const std::int64_t once = with_cache.group_plans();
  with_cache.Next(start);
  CHECK(with_cache.group_plans() == once);
  without_cache.Next(start);
  const std::int64_t afresh = without_cache.group_plans();
  CHECK(once <= afresh);  // pairs and triples can propose the same group
  without_cache.Next(start);
  CHECK(without_cache.group_plans() == 2 * afresh);
}

TEST_CASE(
    "ApproximatePolicy: where the search's result is compared by the policy's own value, the "
    "root's expected reward is the exact value of the whole approximate plan") {
  // 4 robots, 2 destinations within reach, 2 checkpoints: the search changes the root's best
  // candidate, so both are scored by "this decision, then the policy" -- which, for the one
  // kept, is the policy's value from the root, as the exact evaluator of the full plan says.
  std::mt19937 rng(18);
  const hedge::Scenario s = StudyMission(rng, 18, 5, 3);
  REQUIRE(s.num_robots() == 4);
  REQUIRE(s.num_checkpoints() == 2);
  hedge::ApproximatePolicy::Options off;
  off.compare_by_own_policy = false;
  const hedge::MissionState start = hedge::InitialState(s);
  const hedge::Orders compared = hedge::ApproximatePolicy(s).Next(start);
  const hedge::Orders searched = hedge::ApproximatePolicy(s, off).Next(start);
  // Without the comparison the score is "then reactive", a different number.
  CHECK(compared.expected_reward != doctest::Approx(searched.expected_reward).epsilon(1e-6));
  const hedge::Plan plan = hedge::ApproximatePlan(s);
  CHECK(compared.expected_reward == doctest::Approx(plan.evaluation.expected_reward).epsilon(1e-9));
  // Remembered decisions change no order.
  hedge::ApproximatePolicy::Options forgetful;
  forgetful.max_cached_decisions = 0;
  const hedge::Plan afresh = hedge::ApproximatePlan(s, forgetful);
  CHECK(afresh.policy.waypoints == plan.policy.waypoints);
  CHECK(afresh.evaluation.expected_reward == plan.evaluation.expected_reward);
}

// The study of docs/benchmarks.md, opt-in (minutes): missions [HEDGE_STUDY_FIRST,
// HEDGE_STUDY_END) of the 200 (so that shards run side by side), one CSV row each to
// HEDGE_STUDY_CSV (default approximate_study.csv; tools/approximate_study_summary.py
// summarises and draws it):
//   HEDGE_STUDY_FIRST=0 HEDGE_STUDY_END=100 nice -n 10 build/tests/approximate_test
//     -tc='study*' --no-skip
TEST_CASE("study: approximate against exact, reactive and fixed on 200 random missions" *
          doctest::skip()) {
  const auto env = [](const char* name, const char* fallback) {
    const char* value = std::getenv(name);
    return std::string(value != nullptr ? value : fallback);
  };
  const int first = std::stoi(env("HEDGE_STUDY_FIRST", "0"));
  const int end = std::stoi(env("HEDGE_STUDY_END", "200"));
  const std::string path = env("HEDGE_STUDY_CSV", "approximate_study.csv");
  std::FILE* csv = std::fopen(path.c_str(), "w");
  REQUIRE(csv != nullptr);
  fmt::print(csv,
             "serial,robots,destinations,checkpoints,robots_may_idle,within_reach,exact,"
             "approximate,reactive,fixed,bound,exact_seconds,approximate_seconds,"
             "early_finishes\n");
  // HEDGE_STUDY_EXACT: an earlier study CSV whose exact values (and times) are taken for the
  // missions it has with the same sizes, so that a change to the approximate method is measured
  // without solving every mission exactly again (the exact planner's time dominates).
  struct Exact {
    int robots, destinations, checkpoints;
    double value, seconds;
  };
  std::vector<Exact> earlier;
  if (const std::string from = env("HEDGE_STUDY_EXACT", ""); !from.empty()) {
    std::FILE* in = std::fopen(from.c_str(), "r");
    REQUIRE(in != nullptr);
    char line[1024];
    REQUIRE(std::fgets(line, sizeof line, in) != nullptr);  // the header
    while (std::fgets(line, sizeof line, in) != nullptr) {
      int serial, n, m, k, idle, reach;
      Exact e{};
      if (std::sscanf(line, "%d,%d,%d,%d,%d,%d,%lf,%*f,%*f,%*f,%*f,%lf", &serial, &n, &m, &k, &idle,
                      &reach, &e.value, &e.seconds) != 8) {
        continue;
      }
      e.robots = n, e.destinations = m, e.checkpoints = k;
      if (serial >= static_cast<int>(earlier.size())) {
        Exact none{};
        none.robots = -1;
        earlier.resize(serial + 1, none);
      }
      earlier[serial] = e;
    }
    std::fclose(in);
  }
  std::mt19937 rng(19);
  for (int serial = 0; serial < end; ++serial) {
    const hedge::Scenario s = StudyMission(rng, serial, 6, 3);
    if (serial < first) continue;
    const auto t0 = std::chrono::steady_clock::now();
    double exact = 0.0, exact_seconds = 0.0;
    if (serial < static_cast<int>(earlier.size()) && earlier[serial].robots == s.num_robots() &&
        earlier[serial].destinations == s.num_destinations() &&
        earlier[serial].checkpoints == s.num_checkpoints()) {
      exact = earlier[serial].value;
      exact_seconds = earlier[serial].seconds;
    } else {
      exact = hedge::Planner(ExactOptions()).Solve(s).evaluation.expected_reward;
      exact_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    const auto t1 = std::chrono::steady_clock::now();
    const hedge::Plan approximate = hedge::ApproximatePlan(s);
    const auto t2 = std::chrono::steady_clock::now();
    const hedge::PolicyTree reactive = hedge::ReactivePolicy(s);
    const hedge::PolicyTree fixed = hedge::FixedPolicy(s);
    // Early finishes in the approximate plan (the exact plan's are not kept when reused).
    const bool finishes = !approximate.evaluation.finishes.empty();
    fmt::print(
        csv, "{},{},{},{},{},{},{:.12g},{:.12g},{:.12g},{:.12g},{:.12g},{:.3f},{:.3f},{}\n", serial,
        s.num_robots(), s.num_destinations(), s.num_checkpoints(), s.robots_may_idle ? 1 : 0,
        serial % 3 == 0 ? 1 : 0, exact, approximate.evaluation.expected_reward,
        hedge::Evaluate(s, reactive.tree, reactive.policy).expected_reward,
        hedge::Evaluate(s, fixed.tree, fixed.policy).expected_reward, hedge::UpperBound(s).value,
        exact_seconds, std::chrono::duration<double>(t2 - t1).count(), finishes ? 1 : 0);
    std::fflush(csv);
  }
  std::fclose(csv);
}

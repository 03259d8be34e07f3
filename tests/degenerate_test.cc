// Degenerate but valid inputs (issue 7): every plan is drivable, finite, fast, and matches a
// value derived here independently of the planner and the evaluator: a closed form from
// docs/model.md (the derivation is next to each case), or a brute-force search written in this
// file.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <numeric>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <doctest/doctest.h>

#include "hedge/io/scenario_file.h"
#include "hedge/planner.h"
#include "hedge/policy.h"
#include "hedge/scenario.h"

#include "test_support.h"

#ifndef HEDGE_SCENARIO_DIR
#define HEDGE_SCENARIO_DIR "scenarios"
#endif

namespace {

using Eigen::Vector2d;
using hedge::Destination;
using hedge::Robot;
using hedge::Scenario;

// Each case must plan in well under a second in Release; the bound is loose so that the
// sanitizer build (about 10x slower) passes too. A hang fails here rather than timing out.
constexpr double kMaxSolveSeconds = 20.0;

Scenario Make(std::vector<double> checkpoints, std::vector<Robot> robots,
              std::vector<Destination> destinations, double time_cost = 1.0) {
  Scenario s;
  s.name = "degenerate";
  s.time_cost = time_cost;
  s.checkpoints = std::move(checkpoints);
  s.robots = std::move(robots);
  s.destinations = std::move(destinations);
  std::string why;
  REQUIRE_MESSAGE(s.IsValid(&why), "test bug: invalid scenario: " << why);
  return s;
}

// Plans `s` and checks what every case needs: the plan is drivable, every number in it is
// finite, and the planner stops quickly.
hedge::Plan PlanChecked(const Scenario& s) {
  const auto start = std::chrono::steady_clock::now();
  hedge::Plan plan = hedge::Planner().Solve(s);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  CHECK(seconds < kMaxSolveSeconds);
  std::string unreachable;
  CHECK_MESSAGE(hedge::IsDrivable(s, plan.tree, plan.policy, &unreachable), unreachable);
  CHECK(std::isfinite(plan.evaluation.expected_reward));
  CHECK(plan.evaluation.expected_reward == plan.summary.expected_reward);
  for (int id : plan.tree.decision_nodes()) {
    for (int i = 0; i < s.num_robots(); ++i) {
      if (!hedge::Contains(plan.tree.node(id).alive, i)) continue;
      CHECK(plan.policy.waypoint(plan.tree.node(id).decision_index, i).allFinite());
    }
  }
  double total = 0.0;
  for (const auto* list : {&plan.evaluation.outcomes, &plan.evaluation.finishes}) {
    for (const hedge::Outcome& outcome : *list) {
      CHECK(outcome.probability >= 0.0);
      CHECK(outcome.probability <= 1.0);
      CHECK(std::isfinite(outcome.contribution));
      total += outcome.contribution;
      for (const hedge::Route& route : outcome.routes) {
        CHECK(std::isfinite(route.arrival));
        CHECK(std::isfinite(route.reward));
        CHECK(route.completion_probability >= 0.0);
        CHECK(route.completion_probability <= 1.0);
      }
    }
  }
  CHECK(std::abs(total - plan.evaluation.expected_reward) <= 1e-9 * std::max(1.0, std::abs(total)));
  return plan;
}

// |got - want| <= tolerance * max(1, |want|).
bool Close(double got, double want, double tolerance) {
  return std::abs(got - want) <= tolerance * std::max(1.0, std::abs(want));
}
std::string Describe(double got, double want) {
  std::ostringstream out;
  out << std::setprecision(17) << "got " << got << ", want " << want;
  return out.str();
}
// Evaluates each argument once (an exception from the planner fails the test case).
#define CHECK_CLOSE(got, want, tolerance)                                                      \
  do {                                                                                         \
    const double got_value = (got), want_value = (want);                                       \
    CHECK_MESSAGE(Close(got_value, want_value, (tolerance)), Describe(got_value, want_value)); \
  } while (false)

double Straight(const Scenario& s, int robot, int destination) {
  return (s.destinations[destination].position - s.robots[robot].start).norm() /
         s.robots[robot].speed;
}

using hedge::test::BruteForceAssignment;

// One destination, every straight arrival after tau_k: whoever is alive at tau_k and closest
// (earliest straight arrival T_i) completes it. No policy does better (a counted robot must be
// alive at tau_k, since it reports at tau_k or later, and arrives no earlier than T_i), and
// straight lines achieve it. So E = sum_i (M - c T_i) P_i prod_{T_j < T_i} (1 - P_j) with
// P_i = exp(-lambda_i tau_k).
double SingleDestinationValue(const Scenario& s) {
  REQUIRE(s.num_destinations() == 1);
  const int n = s.num_robots();
  const double last = s.checkpoints.empty() ? 0.0 : s.checkpoints.back();
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](int a, int b) { return Straight(s, a, 0) < Straight(s, b, 0); });
  double value = 0.0, nobody_closer = 1.0;
  for (int i : order) {
    REQUIRE_MESSAGE(Straight(s, i, 0) > last, "test bug: robot " << i << " can finish early");
    const double alive = std::exp(-s.robots[i].failure_rate.rate() * last);
    value += (s.destinations[0].reward - s.time_cost * Straight(s, i, 0)) * alive * nobody_closer;
    nobody_closer *= 1.0 - alive;
  }
  return value;
}

// A lone robot from time 0 (docs/model.md "Lone survivor"): it drives straight to the destination
// with the largest P(alive at its report) * (M - c T); it reports at the first checkpoint at
// or after T, or at tau_k when T > tau_k (no report risk when k = 0).
double LoneRobotValue(const Scenario& s) {
  REQUIRE(s.num_robots() == 1);
  double best = -INFINITY;
  for (int d = 0; d < s.num_destinations(); ++d) {
    const double t = Straight(s, 0, d);
    double report = 0.0;
    for (double tau : s.checkpoints) {
      report = tau;
      if (tau >= t) break;
    }
    const double alive = std::exp(-s.robots[0].failure_rate.rate() * report);
    best = std::max(best, alive * (s.destinations[d].reward - s.time_cost * t));
  }
  return best;
}

// max over w in the disc (center, radius) of -sum_k weight_k |w - point_k| (weights >= 0): a
// concave function, so a dense polar grid refined by a pattern search with shrinking steps
// finds its maximum to far better than the tolerances used below.
double MaxOverDisc(const std::vector<std::pair<Vector2d, double>>& terms, const Vector2d& center,
                   double radius) {
  auto f = [&](const Vector2d& w) {
    double value = 0.0;
    for (const auto& [point, weight] : terms) value -= weight * (w - point).norm();
    return value;
  };
  auto project = [&](Vector2d w) {
    const Vector2d delta = w - center;
    return delta.norm() <= radius ? w : Vector2d(center + delta * (radius / delta.norm()));
  };
  Vector2d best = center;
  double best_value = f(center);
  auto consider = [&](const Vector2d& w) {
    const double value = f(w);
    if (value > best_value) best = w, best_value = value;
  };
  constexpr int kRings = 40, kAngles = 720;
  for (int r = 1; r <= kRings; ++r) {
    for (int a = 0; a < kAngles; ++a) {
      const double angle = 2.0 * M_PI * a / kAngles;
      consider(center + radius * r / kRings * Vector2d(std::cos(angle), std::sin(angle)));
    }
  }
  for (const auto& term : terms) consider(project(term.first));  // the kinks
  constexpr int kDirections = 16;
  for (double step = radius / kRings; step > 1e-13 * std::max(1.0, radius);) {
    bool moved = false;
    for (int a = 0; a < kDirections; ++a) {
      const double angle = 2.0 * M_PI * a / kDirections;
      const Vector2d w = project(best + step * Vector2d(std::cos(angle), std::sin(angle)));
      if (f(w) > best_value) best = w, best_value = f(w), moved = true;
    }
    if (!moved) step /= 2;
  }
  return best_value;
}

// The exact plan value for two robots and one checkpoint, by enumerating docs/model.md's discrete
// choices and searching the waypoints. At time 0 each robot either gets a waypoint in its
// reach disc or is sent to finish at a destination it reaches by tau_1 (counted iff it
// survives to tau_1, p_i = exp(-lambda_i tau_1)). At tau_1 = tau_k: both alive take the best
// assignment, a lone survivor its best open destination, counted in full (no failure after
// tau_k); a finisher's destination stays open if it died. With the discrete choices fixed, the
// value separates into one concave problem per robot (MaxOverDisc).
double TwoRobotsOneCheckpoint(const Scenario& s) {
  REQUIRE(s.num_robots() == 2);
  REQUIRE(s.num_checkpoints() == 1);
  const int m = s.num_destinations();
  const double tau = s.checkpoints[0], c = s.time_cost;
  const double p[2] = {std::exp(-s.robots[0].failure_rate.rate() * tau),
                       std::exp(-s.robots[1].failure_rate.rate() * tau)};
  // Best over robot i's waypoint of sum over (destination, probability) of
  // probability * (M_d - c (tau + |d - w| / v_i)); destination -1 earns nothing.
  auto waypoint_value = [&](int i, const std::vector<std::pair<int, double>>& legs) {
    double constant = 0.0;
    std::vector<std::pair<Vector2d, double>> terms;
    for (const auto& [d, probability] : legs) {
      if (d < 0 || probability == 0.0) continue;
      constant += probability * (s.destinations[d].reward - c * tau);
      terms.push_back({s.destinations[d].position, probability * c / s.robots[i].speed});
    }
    return constant + MaxOverDisc(terms, s.robots[i].start, s.robots[i].speed * tau);
  };
  auto reachable = [&](int i, int d) { return Straight(s, i, d) <= tau * (1 + 1e-12); };
  auto finish_value = [&](int i, int d) {
    return p[i] * (s.destinations[d].reward - c * Straight(s, i, d));
  };

  double best = -INFINITY;
  // Both get waypoints. Final assignment pairs (a, b): r1 -> a, r2 -> b (-1: none).
  std::vector<std::pair<int, int>> pairs;
  for (int a = 0; a < m; ++a) {
    for (int b = 0; b < m; ++b) {
      if (a != b) pairs.push_back({a, b});
    }
  }
  if (m == 1) pairs = {{0, -1}, {-1, 0}};
  for (const auto& [a, b] : pairs) {
    double first = -INFINITY, second = -INFINITY;
    for (int lone = 0; lone < m; ++lone) {
      first = std::max(first, waypoint_value(0, {{a, p[0] * p[1]}, {lone, p[0] * (1 - p[1])}}));
      second = std::max(second, waypoint_value(1, {{b, p[0] * p[1]}, {lone, (1 - p[0]) * p[1]}}));
    }
    best = std::max(best, first + second);
  }
  // Robot i finishes at d, robot j gets a waypoint: alone at tau_1 with d closed if i
  // survived, open if it died.
  for (int i = 0; i < 2; ++i) {
    const int j = 1 - i;
    for (int d = 0; d < m; ++d) {
      if (!reachable(i, d)) continue;
      double other = -INFINITY;
      for (int closed = -1; closed < m; ++closed) {  // lone choice after i survived
        if (closed == d || (closed < 0 && m > 1)) continue;
        for (int open = 0; open < m; ++open) {  // lone choice after i died
          other = std::max(other,
                           waypoint_value(j, {{closed, p[j] * p[i]}, {open, p[j] * (1 - p[i])}}));
        }
      }
      best = std::max(best, finish_value(i, d) + other);
      // Both finish, at distinct destinations.
      for (int e = 0; e < m; ++e) {
        if (e == d || !reachable(j, e)) continue;
        best = std::max(best, finish_value(i, d) + finish_value(j, e));
      }
    }
  }
  return best;
}

Scenario Translated(Scenario s, const Vector2d& offset) {
  for (Robot& r : s.robots) r.start += offset;
  for (Destination& d : s.destinations) d.position += offset;
  return s;
}

Scenario ThesisExperiment1() {
  const double rate = std::log(2.0) / 5.0;
  return Make({5.0}, {{"r1", {0, 10}, 1.0, rate}, {"r2", {10, 10}, 1.0, rate}},
              {{"d1", {-10, 0}, 10.0}, {"d2", {10, 0}, 15.0}});
}

}  // namespace

TEST_CASE("Degenerate: the brute force reproduces the thesis' experiment 1 value") {
  // Guards the brute force itself: 0.6598 is the thesis' value, checked in thesis_test.
  CHECK(TwoRobotsOneCheckpoint(ThesisExperiment1()) == doctest::Approx(0.6598).epsilon(1e-4));
}

TEST_CASE("Degenerate: n = 1, the lone robot takes its best reported destination") {
  // c = 0.5, speed 2, tau = (3, 6, 9), rate 0.1:
  //   d1 at distance 8 arrives at 4, reports at 6:  e^-0.6 * (10 - 2)   = 4.390
  //   d2 at distance 6 arrives at 3 = tau_1, reports at 3: e^-0.3 * (9 - 1.5) = 5.556
  //   d3 at distance 30 arrives at 15 > tau_k, reports at 9: e^-0.9 * (20 - 7.5) = 5.082
  const Scenario s = Make({3, 6, 9}, {{"r", {0, 0}, 2.0, 0.1}},
                          {{"d1", {8, 0}, 10.0}, {"d2", {0, 6}, 9.0}, {"d3", {30, 0}, 20.0}}, 0.5);
  const double want = std::exp(-0.3) * 7.5;
  CHECK(LoneRobotValue(s) == doctest::Approx(want).epsilon(1e-15));
  const hedge::Plan plan = PlanChecked(s);
  CHECK_CLOSE(plan.evaluation.expected_reward, want, 1e-12);
  REQUIRE(plan.evaluation.outcomes.size() == 1);
  REQUIRE(plan.evaluation.outcomes[0].routes.size() == 1);
  CHECK(plan.evaluation.outcomes[0].routes[0].destination == 1);
  CHECK(plan.evaluation.outcomes[0].routes[0].arrival == doctest::Approx(3.0));
  CHECK(plan.summary.termination == hedge::PlanTermination::kNothingToOptimise);

  // Without checkpoints nothing can fail: the best M - c T, here d3's 12.5.
  Scenario no_checkpoints = s;
  no_checkpoints.checkpoints.clear();
  CHECK_CLOSE(PlanChecked(no_checkpoints).evaluation.expected_reward, 12.5, 1e-12);
}

TEST_CASE("Degenerate: k = 0 is the plain assignment, exactly min(n, m) pairs even at a loss") {
  // Three robots, two destinations, every reward negative: two robots must still complete.
  const Scenario s =
      Make({}, {{"r1", {0, 0}, 1.0, 0.3}, {"r2", {5, 5}, 2.0, 0.1}, {"r3", {-4, 1}, 0.5, 0.0}},
           {{"d1", {10, 0}, -1.0}, {"d2", {0, 10}, -3.0}}, 0.7);
  const double want = BruteForceAssignment(s, {1, 1, 1});
  CHECK(want < 0.0);
  const hedge::Plan plan = PlanChecked(s);
  CHECK_CLOSE(plan.evaluation.expected_reward, want, 1e-12);
  CHECK(plan.tree.num_decision_nodes() == 0);
}

TEST_CASE("Degenerate: m = 1, the closest survivor completes the only destination") {
  const Scenario s = Make(
      {5.0}, {{"r1", {20, 0}, 1.0, 0.1}, {"r2", {0, 30}, 2.0, 0.2}, {"r3", {-40, 0}, 1.0, 0.05}},
      {{"d", {0, 0}, 50.0}});
  const double want = SingleDestinationValue(s);
  const hedge::Plan plan = PlanChecked(s);
  CHECK_CLOSE(plan.evaluation.expected_reward, want, 1e-9);
}

TEST_CASE("Degenerate: all failure rates zero give the plain optimal assignment") {
  // Failures cannot happen, so every robot's reward counts: M - c * arrival, at best the
  // straight arrival. Some robots can finish before the first checkpoint, some cannot.
  const Scenario s = Make(
      {2.0, 4.0}, {{"r1", {0, 0}, 1.0, 0.0}, {"r2", {10, 0}, 1.5, 0.0}, {"r3", {0, 12}, 1.0, 0.0}},
      {{"d1", {1, 1}, 5.0}, {"d2", {10, 3}, 8.0}, {"d3", {-6, 8}, 12.0}}, 1.3);
  const double want = BruteForceAssignment(s, {1, 1, 1});
  const hedge::Plan plan = PlanChecked(s);
  CHECK_CLOSE(plan.evaluation.expected_reward, want, 1e-9);
}

TEST_CASE("Degenerate: very large failure rates") {
  SUBCASE("rate 1e3 over an interval of 5: everyone dies first, nothing is earned") {
    // exp(-5000) is 0 in double: even a robot on its destination never reports.
    const Scenario s = Make({5.0}, {{"r1", {0, 0}, 1.0, 1e3}, {"r2", {3, 4}, 1.0, 1e3}},
                            {{"d1", {0, 0}, 10.0}, {"d2", {20, 0}, 15.0}});
    CHECK(std::abs(PlanChecked(s).evaluation.expected_reward) <= 1e-300);
  }
  SUBCASE("rate 1e3 over short intervals: survival e^-10 and e^-20") {
    const Scenario one =
        Make({0.01}, {{"r1", {0, 20}, 1.0, 1e3}, {"r2", {25, 0}, 1.0, 1e3}}, {{"d", {0, 0}, 40.0}});
    CHECK_CLOSE(PlanChecked(one).evaluation.expected_reward, SingleDestinationValue(one), 1e-9);
    const Scenario two = Make({0.01, 0.02}, one.robots, one.destinations);
    CHECK_CLOSE(PlanChecked(two).evaluation.expected_reward, SingleDestinationValue(two), 1e-9);
  }
}

TEST_CASE("Degenerate: checkpoints 1e-9 apart") {
  SUBCASE("one destination: the closed form holds for any checkpoints") {
    const Scenario s =
        Make({5.0, 5.0 + 1e-9, 5.0 + 2e-9}, {{"r1", {0, 20}, 1.0, 0.1}, {"r2", {30, 0}, 1.5, 0.2}},
             {{"d", {0, 0}, 40.0}});
    CHECK_CLOSE(PlanChecked(s).evaluation.expected_reward, SingleDestinationValue(s), 1e-9);
  }
  SUBCASE("experiment 1 with a second checkpoint 1e-9 after the first, or before it") {
    // A checkpoint 1e-9 away carries news of failures with probability ~1e-10 and moves the
    // reach by 1e-9: the value is the one-checkpoint value to within ~1e-8.
    const double want = TwoRobotsOneCheckpoint(ThesisExperiment1());
    Scenario after = ThesisExperiment1();
    after.checkpoints = {5.0, 5.0 + 1e-9};
    CHECK_CLOSE(PlanChecked(after).evaluation.expected_reward, want, 1e-6);
    Scenario before = ThesisExperiment1();
    before.checkpoints = {1e-9, 5.0};
    CHECK_CLOSE(PlanChecked(before).evaluation.expected_reward, want, 1e-6);
  }
}

TEST_CASE("Degenerate: a single checkpoint far beyond every arrival") {
  // tau_1 = 1000 and every destination within 30: finishing before tau_1 (counted iff the
  // robot survives to tau_1, P_i = e^{-1000 lambda_i}) beats arriving after it (reward below
  // 30 - 1000), so both robots finish: E = max over assignments of sum_i P_i (M - c T).
  const Scenario s = Make({1000.0}, {{"r1", {0, 0}, 1.0, 1e-3}, {"r2", {10, 10}, 1.0, 2e-3}},
                          {{"d1", {5, 0}, 10.0}, {"d2", {10, 0}, 20.0}, {"d3", {-20, 0}, 30.0}});
  const double want = BruteForceAssignment(s, {std::exp(-1.0), std::exp(-2.0)});
  CHECK(TwoRobotsOneCheckpoint(s) == doctest::Approx(want).epsilon(1e-12));
  CHECK_CLOSE(PlanChecked(s).evaluation.expected_reward, want, 1e-9);

  // A lone robot: the same rule as any lone survivor.
  const Scenario lone = Make({1000.0}, {s.robots[0]}, s.destinations);
  CHECK_CLOSE(PlanChecked(lone).evaluation.expected_reward, LoneRobotValue(lone), 1e-12);
}

TEST_CASE("Degenerate: a robot starting on a destination finishes there at once") {
  // r1 sits on d1 and can finish at t = 0, counted iff it survives to tau_1 (p1 * 10); waiting
  // there instead earns 10 - 5 at tau_1 (p1 * 5). r2 cannot reach d2 (10 away) by tau_1 = 5
  // and heads straight for it: arrival 10, reward 10, counted iff alive at tau_1 (d1 is 100
  // away). E = 10 p1 + 10 p2 with p = e^{-0.5}.
  const Scenario s = Make({5.0}, {{"r1", {0, 0}, 1.0, 0.1}, {"r2", {100, 10}, 1.0, 0.1}},
                          {{"d1", {0, 0}, 10.0}, {"d2", {100, 0}, 20.0}});
  const double want = 20.0 * std::exp(-0.5);
  CHECK(TwoRobotsOneCheckpoint(s) == doctest::Approx(want).epsilon(1e-9));
  const hedge::Plan plan = PlanChecked(s);
  CHECK_CLOSE(plan.evaluation.expected_reward, want, 1e-9);
  REQUIRE(plan.evaluation.finishes.size() == 1);
  REQUIRE(plan.evaluation.finishes[0].routes.size() == 1);
  const hedge::Route& finish = plan.evaluation.finishes[0].routes[0];
  CHECK(finish.robot == 0);
  CHECK(finish.destination == 0);
  CHECK(finish.arrival == 0.0);
  CHECK(finish.completion_probability == doctest::Approx(std::exp(-0.5)));
}

TEST_CASE("Degenerate: two robots at the same start") {
  SUBCASE("thesis experiment 2") {
    const Scenario s = hedge::LoadScenarioFile(HEDGE_SCENARIO_DIR "/thesis_exp2.yaml");
    CHECK_CLOSE(PlanChecked(s).evaluation.expected_reward, TwoRobotsOneCheckpoint(s), 1e-7);
  }
  SUBCASE("identical robots: a symmetric tie") {
    const double rate = std::log(2.0) / 5.0;
    const Scenario s = Make({5.0}, {{"r1", {7, 10}, 1.0, rate}, {"r2", {7, 10}, 1.0, rate}},
                            {{"d1", {-10, 0}, 10.0}, {"d2", {10, 0}, 15.0}});
    CHECK_CLOSE(PlanChecked(s).evaluation.expected_reward, TwoRobotsOneCheckpoint(s), 1e-7);
  }
}

TEST_CASE("Degenerate: destinations at the same point") {
  SUBCASE("two destinations, two robots: closed form and brute force agree") {
    // Both 20 away (no finish before tau_1 = 5). Both alive: (15 - 20) + (10 - 20); alone:
    // the better one, 15 - 20. Straight lines are optimal: every outcome heads for the point.
    const Scenario s = Make({5.0}, {{"r1", {0, 20}, 1.0, 0.1}, {"r2", {20, 0}, 1.0, 0.2}},
                            {{"d1", {0, 0}, 15.0}, {"d2", {0, 0}, 10.0}});
    const double p1 = std::exp(-0.5), p2 = std::exp(-1.0);
    const double want = p1 * p2 * -15.0 + (p1 * (1 - p2) + (1 - p1) * p2) * -5.0;
    CHECK(TwoRobotsOneCheckpoint(s) == doctest::Approx(want).epsilon(1e-9));
    CHECK_CLOSE(PlanChecked(s).evaluation.expected_reward, want, 1e-9);
  }
  SUBCASE("two robots starting on two destinations at one point both finish at once") {
    // Finishing at t = 0 is counted iff the robot survives to tau_1: 10 p1 + 6 p2. The other
    // pairing gives 6 p1 + 10 p2 (less, as p1 > p2); keeping r2 as a backup that completes at
    // tau_1 gives p2 (p1 (6 - 5) + (1 - p1) (10 - 5)), less again.
    const Scenario s = Make({5.0}, {{"r1", {3, 3}, 1.0, 0.1}, {"r2", {3, 3}, 1.0, 0.3}},
                            {{"d1", {3, 3}, 10.0}, {"d2", {3, 3}, 6.0}});
    const double want = 10.0 * std::exp(-0.5) + 6.0 * std::exp(-1.5);
    CHECK(TwoRobotsOneCheckpoint(s) == doctest::Approx(want).epsilon(1e-12));
    const hedge::Plan plan = PlanChecked(s);
    CHECK_CLOSE(plan.evaluation.expected_reward, want, 1e-9);
    CHECK(plan.evaluation.finishes.size() == 1);
  }
  SUBCASE("three destinations, three robots, two checkpoints") {
    // Every robot heads for the one point and arrives after tau_k; those alive at tau_k
    // complete the best rewards, a counted robot pays c T_i: E = sum over survivor sets S at
    // tau_k of P(S) (sum of the |S| largest rewards - c sum_{i in S} T_i).
    const Scenario s =
        Make({2.0, 4.0},
             {{"r1", {0, 10}, 1.0, 0.1}, {"r2", {12, 0}, 2.0, 0.3}, {"r3", {-9, -9}, 1.0, 0.05}},
             {{"d1", {0, 0}, 5.0}, {"d2", {0, 0}, 20.0}, {"d3", {0, 0}, 12.0}}, 0.5);
    std::vector<double> rewards = {20.0, 12.0, 5.0};
    double want = 0.0;
    for (unsigned set = 0; set < 8; ++set) {
      double probability = 1.0, value = 0.0;
      int count = 0;
      for (int i = 0; i < 3; ++i) {
        const double alive = std::exp(-s.robots[i].failure_rate.rate() * 4.0);
        if (set & (1u << i)) {
          probability *= alive;
          value -= s.time_cost * Straight(s, i, 0);
          value += rewards[count++];
        } else {
          probability *= 1.0 - alive;
        }
      }
      want += probability * value;
    }
    CHECK_CLOSE(PlanChecked(s).evaluation.expected_reward, want, 1e-9);
  }
}

TEST_CASE("Degenerate: coordinates of size 1e6 are valid") {
  const Scenario s = Translated(ThesisExperiment1(), {1e6, -1e6});
  CHECK(s.IsValid(nullptr));
  CHECK_NOTHROW(hedge::ParseScenario(R"(
checkpoints: [5.0]
robots:
  - {name: r1, start: [1000000, 1000010], failure_rate: 0.1}
destinations:
  - {name: d1, position: [-1e6, 2.5e6], reward: 10}
)"));
}

// Far from the origin the reach checks must allow for rounding of the coordinates' size
// (ulp(1e6) ~ 1.2e-10), not an absolute 1e-12 (hedge::ReachTolerance).
TEST_CASE("Degenerate: coordinates of size 1e6 plan like the untranslated scenario") {
  SUBCASE("experiment 1 moved by (1e6, -1e6)") {
    const Scenario s = Translated(ThesisExperiment1(), {1e6, -1e6});
    CHECK_CLOSE(PlanChecked(s).evaluation.expected_reward,
                TwoRobotsOneCheckpoint(ThesisExperiment1()), 1e-6);
  }
  SUBCASE("one destination moved by (-1e6, 1e6)") {
    const Scenario s = Translated(
        Make({5.0}, {{"r1", {20, 0}, 1.0, 0.1}, {"r2", {0, 30}, 2.0, 0.2}}, {{"d", {0, 0}, 50.0}}),
        {-1e6, 1e6});
    CHECK_CLOSE(PlanChecked(s).evaluation.expected_reward, SingleDestinationValue(s), 1e-6);
  }
}

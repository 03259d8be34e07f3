// The clairvoyant bound (docs/model.md "An upper bound: the failure times known in advance"):
// never below the exact optimum, the plain assignment without failures, and its sampled form
// against the exact enumeration and against an independent Monte Carlo of the failure times.
#include "hedge/bound.h"

#include <doctest/doctest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "hedge/planner.h"
#include "test_support.h"

namespace {

using hedge::test::BruteForceBest;
using hedge::test::Describe;
using hedge::test::RandomScenario;

hedge::Scenario ReachableMission(std::mt19937& rng, int n, int m, int k, int serial) {
  hedge::Scenario s = RandomScenario(rng, n, m, k, serial, hedge::test::WithinReachStyle());
  s.name = "reachable-" + std::to_string(serial);
  return s;
}

// 2-4 robots and destinations, 1-3 checkpoints; every third mission lets destinations lie
// within reach (early finishes), every other one lets robots idle.
std::vector<hedge::Scenario> SmallMissions(int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<hedge::Scenario> missions;
  for (int serial = 0; serial < count; ++serial) {
    const int n = 2 + serial % 3, m = 2 + (serial / 3) % 3, k = 1 + serial % 3;
    hedge::Scenario s;
    if (serial % 3 == 0) {
      s = ReachableMission(rng, n, m, k, serial);
    } else {
      s = RandomScenario(rng, n, m, n == 4 ? std::min(k, 2) : k, serial);
    }
    s.robots_may_idle = serial % 2 == 1;
    missions.push_back(s);
  }
  return missions;
}

}  // namespace

TEST_CASE("BoundOptions: defaults valid, bad values named") {
  std::string why;
  CHECK(hedge::BoundOptions{}.IsValid(&why));
  hedge::BoundOptions options;
  options.num_samples = 1;
  options.max_exact_patterns = -3;
  CHECK_FALSE(options.IsValid(&why));
  CHECK(why == "max_exact_patterns = -3: must be >= 0\nnum_samples = 1: must be >= 2");
  const hedge::Scenario s = hedge::test::LoadShipped("thesis_exp1.yaml");
  CHECK_THROWS_WITH_AS(hedge::UpperBound(s, options), doctest::Contains("num_samples = 1"),
                       std::invalid_argument);
}

TEST_CASE("UpperBound is never below the exact optimum on 30 small random missions") {
  hedge::Planner::Options options;
  options.num_threads = 1;
  int with_finishes = 0, idle = 0;
  for (const hedge::Scenario& s : SmallMissions(30, 19)) {
    CAPTURE(Describe(s));
    const hedge::Plan plan = hedge::Planner(options).Solve(s);
    const hedge::Bound bound = hedge::UpperBound(s);
    CHECK(bound.method == "clairvoyant-exact");
    CHECK_FALSE(bound.confidence.has_value());
    CHECK(bound.value >= plan.evaluation.expected_reward - 1e-9 * (1 + std::abs(bound.value)));
    CHECK(bound.value <= bound.no_failure_value + 1e-12);
    with_finishes += plan.evaluation.finishes.empty() ? 0 : 1;
    idle += s.robots_may_idle ? 1 : 0;
  }
  // The sample covers what it claims to.
  CHECK(with_finishes >= 3);
  CHECK(idle == 15);
}

TEST_CASE("UpperBound without failures is the plain optimal assignment") {
  std::mt19937 rng(7);
  for (int serial = 0; serial < 10; ++serial) {
    hedge::Scenario s = RandomScenario(rng, 2 + serial % 4, 2 + serial % 3, 1 + serial % 3, serial);
    for (hedge::Robot& r : s.robots) r.failure_rate = 0.0;
    s.robots_may_idle = true;
    CAPTURE(Describe(s));
    // With idling allowed the plan earns max(psi, 0) pairs: the brute force on clipped psi.
    Eigen::MatrixXd psi = hedge::test::StraightRewards(s).cwiseMax(0.0);
    const hedge::Bound bound = hedge::UpperBound(s);
    CHECK(bound.value == doctest::Approx(BruteForceBest(psi).total).epsilon(1e-12));
    CHECK(bound.value ==
          doctest::Approx(hedge::Planner().Solve(s).evaluation.expected_reward).epsilon(1e-9));
  }
}

TEST_CASE(
    "UpperBound: the sampled bound converges to the exact one, and agrees with failure "
    "times drawn independently") {
  std::mt19937 rng(3);
  const hedge::Scenario s = ReachableMission(rng, 3, 3, 3, 0);
  CAPTURE(Describe(s));
  const hedge::Bound exact = hedge::UpperBound(s);
  REQUIRE(exact.method == "clairvoyant-exact");
  hedge::BoundOptions options;
  options.max_exact_patterns = 0;
  options.num_samples = 20000;
  const hedge::Bound sampled = hedge::UpperBound(s, options);
  CHECK(sampled.method == "clairvoyant-sampled");
  REQUIRE(sampled.confidence.has_value());
  CHECK(*sampled.confidence == 0.95);
  CHECK(sampled.num_samples == 20000);
  CHECK(sampled.standard_error > 0.0);
  CHECK(std::abs(sampled.mean - exact.value) <= 4 * sampled.standard_error);
  CHECK(sampled.value ==
        doctest::Approx(sampled.mean + 1.6448536269514722 * sampled.standard_error));
  // The same seed, the same bound.
  CHECK(hedge::UpperBound(s, options).value == sampled.value);

  // Independently: exponential failure times, the rule of docs/model.md written out
  // (counted iff alive at the first checkpoint at or after the fastest arrival, tau_k if
  // later), and a brute-force matching.
  std::mt19937_64 times(11);
  const int trials = 20000;
  double sum = 0.0, sum_squares = 0.0;
  const double last = s.checkpoints.back();
  for (int t = 0; t < trials; ++t) {
    Eigen::MatrixXd w(s.num_robots(), s.num_destinations());
    for (int i = 0; i < s.num_robots(); ++i) {
      std::exponential_distribution<double> failure(s.robots[i].failure_rate.rate());
      const double dies = failure(times);
      for (int d = 0; d < s.num_destinations(); ++d) {
        const double arrival =
            (s.destinations[d].position - s.robots[i].start).norm() / s.robots[i].speed;
        double report = last;
        for (double tau : s.checkpoints) {
          if (tau >= arrival) {
            report = tau;
            break;
          }
        }
        const double reward = s.destinations[d].reward - s.time_cost * arrival;
        w(i, d) = dies > report ? std::max(0.0, reward) : 0.0;
      }
    }
    const double value = BruteForceBest(w).total;
    sum += value;
    sum_squares += value * value;
  }
  const double mean = sum / trials;
  const double se = std::sqrt((sum_squares / trials - mean * mean) / (trials - 1));
  CHECK(std::abs(mean - exact.value) <= 4 * se);
}

TEST_CASE(
    "UpperBound: too many patterns are sampled; a stopped sampling falls back to the "
    "no-failure matching") {
  std::mt19937 rng(5);
  const hedge::Scenario s = ReachableMission(rng, 12, 12, 3, 0);
  const hedge::Bound sampled = hedge::UpperBound(s);
  CHECK(sampled.method == "clairvoyant-sampled");
  CHECK(sampled.num_samples == hedge::BoundOptions{}.num_samples);
  CHECK(sampled.value <= sampled.no_failure_value);
  hedge::CancellationToken token;
  token.Cancel();
  const hedge::Bound stopped = hedge::UpperBound(s, {}, hedge::StopCondition().WithToken(token));
  CHECK(stopped.method == "no-failure");
  CHECK(stopped.value == sampled.no_failure_value);
  CHECK_FALSE(stopped.confidence.has_value());
}

TEST_CASE(
    "UpperBound: a stopped enumeration is a partial bound, the patterns not reached at the "
    "no-failure matching") {
  std::mt19937 rng(7);
  const hedge::Scenario s = ReachableMission(rng, 4, 4, 2, 0);
  const hedge::Bound exact = hedge::UpperBound(s);
  REQUIRE(exact.method == "clairvoyant-exact");
  hedge::CancellationToken token;
  token.Cancel();
  const hedge::Bound stopped = hedge::UpperBound(s, {}, hedge::StopCondition().WithToken(token));
  // Stopped before the first pattern: every pattern is counted at the no-failure matching.
  CHECK(stopped.method == "clairvoyant-partial");
  CHECK(stopped.num_patterns == 0);
  CHECK(stopped.value == exact.no_failure_value);
  CHECK(stopped.value >= exact.value);
  CHECK_FALSE(stopped.confidence.has_value());
}

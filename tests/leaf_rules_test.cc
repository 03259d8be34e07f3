// The production leaf rules (src/model/leaf_rules.h) against the independent reference copy
// written from docs/model.md (tests/oracles/reference_rules.h), on random cases.
#include "model/leaf_rules.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <doctest/doctest.h>

#include "oracles/reference_rules.h"

namespace {

struct Case {
  hedge::Scenario scenario;
  int j = 0;
  std::vector<int> robots;
  std::vector<Eigen::Vector2d> positions;
  hedge::DestinationSet open = 0;
  std::vector<bool> open_flags;
};

// Rewards straddle 0 so that negative psi (where idling matters) is common.
Case RandomCase(std::mt19937_64& rng, bool may_idle) {
  std::uniform_real_distribution<double> coordinate(-10.0, 10.0), reward(-5.0, 20.0),
      speed(0.3, 2.0), rate(0.0, 0.4), cost(0.2, 2.0);
  std::uniform_int_distribution<int> robots(1, 4), destinations(1, 5), checkpoints(0, 4);
  Case c;
  hedge::Scenario& s = c.scenario;
  s.robots_may_idle = may_idle;
  s.time_cost = cost(rng);
  const int k = checkpoints(rng);
  double t = 0.0;
  for (int j = 0; j < k; ++j)
    s.checkpoints.push_back(t += std::uniform_real_distribution<double>(0.5, 6.0)(rng));
  const int n = robots(rng), m = destinations(rng);
  for (int i = 0; i < n; ++i) {
    s.robots.push_back(
        {"r" + std::to_string(i), {coordinate(rng), coordinate(rng)}, speed(rng), rate(rng)});
  }
  for (int d = 0; d < m; ++d) {
    s.destinations.push_back(
        {"d" + std::to_string(d), {coordinate(rng), coordinate(rng)}, reward(rng)});
  }
  c.j = std::uniform_int_distribution<int>(0, k)(rng);
  for (int i = 0; i < n; ++i) {
    if (rng() % 3 != 0 || c.robots.empty()) {
      c.robots.push_back(i);
      c.positions.push_back({coordinate(rng), coordinate(rng)});
    }
  }
  c.open_flags.assign(m, false);
  for (int d = 0; d < m; ++d) {
    if (rng() % 4 != 0) {
      c.open |= hedge::DestinationSet{1} << d;
      c.open_flags[d] = true;
    }
  }
  return c;
}

}  // namespace

TEST_CASE(
    "DriveTo: arrival, psi, report checkpoint and report chance as docs/model.md defines them") {
  std::mt19937_64 rng(1);
  for (int trial = 0; trial < 2000; ++trial) {
    const Case c = RandomCase(rng, false);
    const hedge::Scenario& s = c.scenario;
    for (std::size_t r = 0; r < c.robots.size(); ++r) {
      for (int d = 0; d < s.num_destinations(); ++d) {
        CAPTURE(trial);
        const int i = c.robots[r];
        const hedge::internal::Drive drive = hedge::internal::DriveTo(s, i, c.j, c.positions[r], d);
        const double arrival = hedge::oracle::Arrival(s, i, c.j, c.positions[r], d);
        CHECK(drive.arrival == doctest::Approx(arrival).epsilon(1e-13));
        CHECK(drive.reward ==
              doctest::Approx(hedge::oracle::Psi(s, i, c.j, c.positions[r], d)).epsilon(1e-12));
        CHECK(drive.report == hedge::oracle::ReportAt(s, c.j, arrival));
        CHECK(drive.report_probability ==
              doctest::Approx(hedge::oracle::Survive(s, i, c.j, drive.report)).epsilon(1e-12));
        CHECK(drive.ExpectedReward() ==
              doctest::Approx(hedge::oracle::Counted(s, i, c.j, c.positions[r], d)).epsilon(1e-12));
        // The gradient by central differences of the reference psi.
        const double h = 1e-6;
        for (int axis = 0; axis < 2; ++axis) {
          Eigen::Vector2d plus = c.positions[r], minus = c.positions[r];
          plus[axis] += h;
          minus[axis] -= h;
          const double numeric =
              (hedge::oracle::Psi(s, i, c.j, plus, d) - hedge::oracle::Psi(s, i, c.j, minus, d)) /
              (2 * h);
          CHECK(drive.d_reward_d_from[axis] == doctest::Approx(numeric).epsilon(1e-6));
        }
      }
    }
  }
}

TEST_CASE(
    "BestLoneDestination: the best expected counted reward, idling only when allowed and better") {
  std::mt19937_64 rng(2);
  int idled = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    const bool may_idle = trial % 2 == 1;
    const Case c = RandomCase(rng, may_idle);
    const hedge::Scenario& s = c.scenario;
    CAPTURE(trial);
    const int i = c.robots[0];
    const int d = hedge::internal::BestLoneDestination(s, i, c.j, c.positions[0], c.open);
    const double value = d < 0 ? 0.0 : hedge::oracle::Counted(s, i, c.j, c.positions[0], d);
    CHECK(value ==
          doctest::Approx(hedge::oracle::LoneValue(s, i, c.j, c.positions[0], c.open_flags))
              .epsilon(1e-12));
    if (d >= 0) CHECK(c.open_flags[d]);
    if (c.open != 0 && !may_idle) CHECK(d >= 0);
    idled += d < 0 && c.open != 0 ? 1 : 0;
  }
  CHECK(idled > 100);  // the cases do exercise idling
}

TEST_CASE(
    "BestAssignment: the best total psi over one-to-one (or, with idling, partial) assignments") {
  std::mt19937_64 rng(3);
  int idled = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    const bool may_idle = trial % 2 == 1;
    const Case c = RandomCase(rng, may_idle);
    const hedge::Scenario& s = c.scenario;
    CAPTURE(trial);
    const std::vector<int> destination =
        hedge::internal::BestAssignment(s, c.j, c.robots, c.positions, c.open);
    REQUIRE(destination.size() == c.robots.size());
    double total = 0.0;
    int pairs = 0;
    std::vector<bool> used(s.num_destinations(), false);
    for (std::size_t r = 0; r < c.robots.size(); ++r) {
      const int d = destination[r];
      if (d < 0) continue;
      REQUIRE(c.open_flags[d]);
      CHECK_FALSE(used[d]);
      used[d] = true;
      ++pairs;
      total += hedge::oracle::Psi(s, c.robots[r], c.j, c.positions[r], d);
    }
    const int open = static_cast<int>(std::count(c.open_flags.begin(), c.open_flags.end(), true));
    const int full = std::min(static_cast<int>(c.robots.size()), open);
    if (!may_idle) CHECK(pairs == full);
    idled += pairs < full ? 1 : 0;
    const double expected =
        hedge::oracle::AssignmentValue(s, c.j, c.robots, c.positions, c.open_flags);
    if (pairs == 0 && open == 0) continue;
    CHECK(total == doctest::Approx(expected).epsilon(1e-11));
  }
  CHECK(idled > 100);
}

TEST_CASE("DriveTo: a robot standing on its destination at tau_j < tau_k reports at tau_{j+1}") {
  // docs/model.md "Reward": the first checkpoint after the decision that ordered it; at tau_k
  // nobody fails any more, so the report is certain.
  hedge::Scenario s;
  s.checkpoints = {2.0, 5.0};
  s.robots = {{"r", {3, 4}, 1.0, 0.1}};
  s.destinations = {{"d", {3, 4}, 10.0}};
  for (int j = 0; j <= 2; ++j) {
    CAPTURE(j);
    const hedge::internal::Drive drive = hedge::internal::DriveTo(s, 0, j, {3, 4}, 0);
    CHECK(drive.arrival == s.CheckpointTime(j));
    CHECK(drive.report == std::min(j + 1, 2));
    CHECK(drive.report == hedge::oracle::ReportAt(s, j, drive.arrival));
  }
  CHECK(hedge::internal::DriveTo(s, 0, 1, {3, 4}, 0).report_probability ==
        doctest::Approx(std::exp(-0.1 * 3.0)).epsilon(1e-15));
  CHECK(hedge::internal::DriveTo(s, 0, 2, {3, 4}, 0).report_probability == 1.0);
  // One arriving at exactly tau_2 from tau_1 reports at tau_2.
  CHECK(hedge::internal::DriveTo(s, 0, 1, {3, 1}, 0).report == 2);
}

// ScheduleOptimizer: the best checkpoint times, checked against brute-force scans with the
// planner, fresh plans of the reported schedules, and finite differences of E* itself.
#include "hedge/schedule.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <doctest/doctest.h>

#include "../src/analysis/schedule_search.h"
#include "hedge/planner.h"
#include "hedge/render/schedule_figure.h"
#include "test_support.h"

namespace {

using hedge::Planner;
using hedge::Scenario;
using hedge::ScheduleOptimizer;

// E* of `checkpoints` by a fresh planner solve.
double PlannedValue(Scenario scenario, const std::vector<double>& checkpoints,
                    const Planner::Options& options = {}) {
  scenario.checkpoints = checkpoints;
  return Planner(options).Solve(scenario).evaluation.expected_reward;
}

// The brute-force reference: E*(tau_1, H) at `points` evenly spaced tau_1 strictly inside
// (0, H), independent of the optimizer's own scan (a different grid).
std::pair<double, double> DenseScan(const Scenario& scenario, double horizon, int points) {
  double best = -INFINITY, at = 0.0;
  for (int i = 1; i <= points; ++i) {
    const double tau = horizon * i / (points + 1);
    const double value = PlannedValue(scenario, {tau, horizon});
    if (value > best) best = value, at = tau;
  }
  return {at, best};
}

ScheduleOptimizer::Options WithCheckpoints(int k) {
  ScheduleOptimizer::Options options;
  options.checkpoints = k;
  options.num_threads = 2;
  return options;
}

}  // namespace

TEST_CASE("Options: defaults are valid, bad values are named") {
  std::string why;
  CHECK(ScheduleOptimizer::Options{}.IsValid(&why));
  ScheduleOptimizer::Options options;
  options.checkpoints = 0;
  CHECK_FALSE(options.IsValid(&why));
  CHECK(why.find("checkpoints = 0") != std::string::npos);
  options = {};
  options.min_gap = -1;
  CHECK_FALSE(options.IsValid(&why));
  CHECK(why.find("min_gap = -1") != std::string::npos);
  options = {};
  options.horizon = -2;
  CHECK_FALSE(options.IsValid(&why));
  CHECK(why.find("horizon = -2") != std::string::npos);
  CHECK_THROWS_WITH_AS(ScheduleOptimizer{options}, doctest::Contains("horizon = -2"),
                       std::invalid_argument);
}

TEST_CASE("Box: the projection is the nearest allowed schedule") {
  hedge::internal::ScheduleBox box;
  box.horizon = 6;
  box.gap = 1;
  box.free = 3;
  // Allowed schedules stay where they are.
  CHECK(box.Project({1.5, 3.0, 4.5}) == std::vector<double>{1.5, 3.0, 4.5});
  // Out of order and crowded: by hand, the gap-shifted y = x - j = (3.2, 1.0, 1.8) violates the
  // order everywhere, and its least-squares monotone fit is the mean, 2.0, so x = (2, 3, 4).
  const std::vector<double> p = box.Project({3.2, 2.0, 3.8});
  REQUIRE(p.size() == 3);
  CHECK(p[0] == doctest::Approx(2.0));
  CHECK(p[1] == doctest::Approx(3.0));
  CHECK(p[2] == doctest::Approx(4.0));
  // Clipped to the box: tau_1 >= 1, tau_3 <= H - 1.
  const std::vector<double> q = box.Project({-4, 9, 12});
  CHECK(q[0] == doctest::Approx(1.0));
  CHECK(q[2] == doctest::Approx(5.0));
  CHECK(box.Allows(q));
  CHECK_FALSE(box.Allows({0.5, 3, 4}));
}

TEST_CASE("K = 2: the scan and its refinement match a dense brute-force scan, never below it") {
  const Scenario scenario = hedge::test::LoadShipped("thesis_exp3.yaml");
  const ScheduleOptimizer::Result result = ScheduleOptimizer(WithCheckpoints(2)).Optimize(scenario);
  const auto [at, value] = DenseScan(scenario, 6.0, 1200);
  REQUIRE(result.best.checkpoints.size() == 2);
  CHECK(result.best.checkpoints.back() == 6.0);
  CHECK(result.best.expected_reward >= value - 1e-12);
  // Within the optimizer's scan spacing (H / 398) of the reference's best point.
  CHECK(std::abs(result.best.checkpoints.front() - at) <= 6.0 / 398);
  // The thesis' (3, 6): moving the first checkpoint raises the expected reward by about a tenth.
  REQUIRE(result.given);
  CHECK(result.given->expected_reward == PlannedValue(scenario, {3.0, 6.0}));
  CHECK(result.best.expected_reward > 1.05 * result.given->expected_reward);
  // The landscape is the scan, increasing in tau_1, with the optimum on it.
  REQUIRE(result.landscape.size() >= 399);
  CHECK(std::is_sorted(result.landscape.begin(), result.landscape.end()));
  const double top =
      std::max_element(result.landscape.begin(), result.landscape.end(), [](auto& a, auto& b) {
        return a.second < b.second;
      })->second;
  CHECK(top == result.best.expected_reward);
}

TEST_CASE("The reported expected reward is exactly a fresh plan of the reported schedule") {
  const Scenario scenario = hedge::test::LoadShipped("thesis_fig14.yaml");
  for (int k : {2, 4}) {
    CAPTURE(k);
    const ScheduleOptimizer::Result result =
        ScheduleOptimizer(WithCheckpoints(k)).Optimize(scenario);
    REQUIRE(static_cast<int>(result.best.checkpoints.size()) == k);
    CHECK(result.best.expected_reward == PlannedValue(scenario, result.best.checkpoints));
    CHECK(result.plan.evaluation.expected_reward == result.best.expected_reward);
    CHECK(result.plan.scenario.checkpoints == result.best.checkpoints);
    if (k == 4)
      CHECK(result.evenly_spaced.expected_reward == PlannedValue(scenario, {1.5, 3.0, 4.5, 6.0}));
    CHECK(result.best.expected_reward >= result.evenly_spaced.expected_reward);
    if (k == 4) {
      // The thesis' Figure 14 schedule (2, 3, 4.8, 6) is a start, so the best is at least it.
      REQUIRE(result.given);
      CHECK(result.best.expected_reward >= result.given->expected_reward);
    }
  }
}

TEST_CASE("E*_K never decreases with K, and a large cost keeps one checkpoint") {
  const Scenario scenario = hedge::test::LoadShipped("thesis_exp1.yaml");
  ScheduleOptimizer::Options options;
  options.max_checkpoints = 4;
  options.num_threads = 2;
  const ScheduleOptimizer::Result result = ScheduleOptimizer(options).Optimize(scenario);
  REQUIRE(result.by_count.size() == 4);
  for (std::size_t k = 1; k < result.by_count.size(); ++k) {
    CAPTURE(k);
    CHECK(result.by_count[k].best.expected_reward >= result.by_count[k - 1].best.expected_reward);
    CHECK(result.by_count[k].best.expected_reward >=
          result.by_count[k].evenly_spaced.expected_reward);
  }
  // Experiment 1 (one checkpoint at 5, H = 5): one more, placed well, gains far more than the
  // first few hundredths.
  CHECK(result.by_count[1].best.expected_reward > result.by_count[0].best.expected_reward + 0.05);
  // Without a cost the most checkpoints win (ties to the fewest).
  CHECK(result.best_count >= 2);
  // Rewards are at most 25 in all, so a cost of 100 per checkpoint can never pay.
  options.cost = 100;
  const ScheduleOptimizer::Result costly = ScheduleOptimizer(options).Optimize(scenario);
  CHECK(costly.best_count == 1);
  CHECK(costly.best.checkpoints == std::vector<double>{5.0});
  CHECK(costly.by_count[2].net_reward ==
        doctest::Approx(costly.by_count[2].best.expected_reward - 200));
}

TEST_CASE("Gradient: the envelope derivative matches finite differences of E* (re-planned)") {
  Scenario scenario = hedge::test::LoadShipped("thesis_fig14.yaml");
  scenario.checkpoints = {2.2, 3.7, 6.0};
  const hedge::Plan plan = Planner().Solve(scenario);
  // Moving the waypoints with the times at fixed scaled offsets changes nothing at the times.
  const std::optional<double> same =
      hedge::internal::ValueAtFixedOffsets(plan, scenario.checkpoints);
  REQUIRE(same);
  CHECK(*same == doctest::Approx(plan.evaluation.expected_reward).epsilon(1e-12));
  hedge::internal::ScheduleBox box;
  box.horizon = 6;
  box.gap = 1e-6;
  box.free = 2;
  const std::vector<double> gradient = hedge::internal::ScheduleGradient(plan, box, 1e-6, nullptr);
  REQUIRE(gradient.size() == 2);
  const double h = 1e-4;
  for (int j = 0; j < 2; ++j) {
    CAPTURE(j);
    std::vector<double> up = scenario.checkpoints, down = scenario.checkpoints;
    up[j] += h;
    down[j] -= h;
    const double replanned = (PlannedValue(scenario, up) - PlannedValue(scenario, down)) / (2 * h);
    CHECK(gradient[j] == doctest::Approx(replanned).epsilon(1e-4).scale(1.0));
    CHECK(std::abs(gradient[j]) > 1e-4);  // a real slope, not a flat spot
  }
}

TEST_CASE("Three robots: the best schedule is at least the given and evenly spaced ones") {
  const Scenario scenario = hedge::test::LoadShipped("three_robots.yaml");
  ScheduleOptimizer::Options options = WithCheckpoints(2);
  // A three-robot plan takes up to a second here: a coarse scan, one loose refinement.
  options.scan_points = 12;
  options.refined_starts = 1;
  options.time_tolerance = 1e-3;
  const ScheduleOptimizer::Result result = ScheduleOptimizer(options).Optimize(scenario);
  REQUIRE(result.best.checkpoints.size() == 2);
  CHECK(result.best.expected_reward == PlannedValue(scenario, result.best.checkpoints));
  REQUIRE(result.given);
  CHECK(result.best.expected_reward >= result.given->expected_reward);
  CHECK(result.best.expected_reward >= result.evenly_spaced.expected_reward);
  // Independent: a coarse brute-force scan on another grid never beats it.
  for (double tau : {0.7, 3.1, 5.5}) {
    CHECK(result.best.expected_reward >= PlannedValue(scenario, {tau, 6.0}) - 1e-12);
  }
}

TEST_CASE("Early finishes: E* jumps where a destination comes into reach, the scan copes") {
  const Scenario scenario = hedge::test::LoadShipped("early_finish.yaml");
  const ScheduleOptimizer::Result result = ScheduleOptimizer(WithCheckpoints(2)).Optimize(scenario);
  const auto [at, value] = DenseScan(scenario, 8.0, 500);
  CHECK(result.best.expected_reward >= value - 1e-12);
  CHECK(result.best.expected_reward == PlannedValue(scenario, result.best.checkpoints));
}

TEST_CASE("Min gap, horizon and bad schedules") {
  Scenario scenario = hedge::test::LoadShipped("thesis_exp3.yaml");
  ScheduleOptimizer::Options options = WithCheckpoints(3);
  options.min_gap = 1.5;
  options.grid_points = 8;
  const ScheduleOptimizer::Result result = ScheduleOptimizer(options).Optimize(scenario);
  double previous = 0;
  for (double t : result.best.checkpoints) {
    CHECK(t - previous >= 1.5 - 1e-9);
    previous = t;
  }
  options.min_gap = 2.5;  // three gaps of 2.5 do not fit in 6
  CHECK_THROWS_WITH_AS(ScheduleOptimizer(options).Optimize(scenario),
                       doctest::Contains("min_gap = 2.5"), std::invalid_argument);
  scenario.checkpoints.clear();
  CHECK_THROWS_WITH_AS(ScheduleOptimizer(WithCheckpoints(2)).Optimize(scenario),
                       doctest::Contains("no checkpoints"), std::invalid_argument);
  ScheduleOptimizer::Options with_horizon = WithCheckpoints(2);
  with_horizon.horizon = 6;
  with_horizon.scan_points = 30;
  const ScheduleOptimizer::Result from_horizon = ScheduleOptimizer(with_horizon).Optimize(scenario);
  CHECK(from_horizon.best.checkpoints.back() == 6.0);
  CHECK_FALSE(from_horizon.given);
}

TEST_CASE("Stopping: a cancelled search and an evaluation budget still return a plan") {
  const Scenario scenario = hedge::test::LoadShipped("thesis_exp3.yaml");
  hedge::CancellationToken token;
  token.Cancel();
  const ScheduleOptimizer::Result cancelled =
      ScheduleOptimizer(WithCheckpoints(2))
          .Optimize(scenario, hedge::StopCondition().WithToken(token));
  CHECK(cancelled.summary.termination == hedge::ScheduleTermination::kCancelled);
  // The inner plans see the cancellation too (issue 20), so they are cut short: the value is
  // that of the plan returned, exact, and no better than a full plan of the same schedule.
  CHECK(cancelled.plan.evaluation.expected_reward == cancelled.best.expected_reward);
  CHECK(cancelled.best.expected_reward <=
        PlannedValue(scenario, cancelled.best.checkpoints) + 1e-12);
  ScheduleOptimizer::Options budget = WithCheckpoints(2);
  budget.max_evaluations = 20;
  const ScheduleOptimizer::Result limited = ScheduleOptimizer(budget).Optimize(scenario);
  CHECK(limited.summary.termination == hedge::ScheduleTermination::kEvaluationLimit);
  // The budget, plus the few forced solves (count 1, evenly spaced, the given schedule).
  CHECK(limited.summary.evaluations <= 20 + 4);
}

TEST_CASE("Figures: each kind renders, and a result without its data is refused") {
  const Scenario scenario = hedge::test::LoadShipped("thesis_exp3.yaml");
  ScheduleOptimizer::Options options = WithCheckpoints(2);
  options.scan_points = 40;
  const ScheduleOptimizer::Result two = ScheduleOptimizer(options).Optimize(scenario);
  const std::string svg = hedge::RenderScheduleToString(two, hedge::ScheduleFigure::kLandscape, {},
                                                        hedge::ImageFormat::kSvg);
  CHECK(svg.find("<svg") != std::string::npos);
  CHECK(!hedge::RenderScheduleToString(two, hedge::ScheduleFigure::kValueByCount, {},
                                       hedge::ImageFormat::kPng)
             .empty());
  CHECK_THROWS_AS(hedge::RenderScheduleToString(two, hedge::ScheduleFigure::kHeatMap, {},
                                                hedge::ImageFormat::kSvg),
                  std::invalid_argument);
  options.checkpoints = 3;
  options.grid_points = 6;
  const ScheduleOptimizer::Result three = ScheduleOptimizer(options).Optimize(scenario);
  CHECK(three.heat_map.tau.size() == 6);
  CHECK(!hedge::RenderScheduleToString(three, hedge::ScheduleFigure::kHeatMap, {},
                                       hedge::ImageFormat::kPdf)
             .empty());
  CHECK(hedge::ParseScheduleFigure("heat_map") == hedge::ScheduleFigure::kHeatMap);
}

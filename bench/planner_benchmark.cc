// Solve time as the number of checkpoints k and robots n grow, and the evaluator's cost.
// Run: build/bench/hedge_bench   (Release build)
#include <algorithm>
#include <cmath>
#include <optional>
#include <ctime>
#include <random>
#include <utility>
#include <vector>
#include <string>

#include <benchmark/benchmark.h>
#include <fmt/format.h>

#include "hedge/belief_tree.h"
#include "hedge/evaluate.h"
#include "hedge/planner.h"

#include "families.h"

namespace {

// Figure 14's two robots with k evenly spaced checkpoints in (0, 6].
hedge::Scenario TwoRobots(int k) {
  hedge::Scenario s;
  s.name = fmt::format("fig14-k{}", k);
  for (int j = 1; j <= k; ++j) s.checkpoints.push_back(6.0 * j / k);
  s.robots = {{"r1", {0.0, 10.0}, 1.0, std::log(2.0) / 6.0},
              {"r2", {10.0, 10.0}, 1.0, std::log(10.0 / 3.0) / 6.0}};
  s.destinations = {{"d1", {-10.0, 0.0}, 10.0}, {"d2", {10.0, 0.0}, 15.0}};
  return s;
}

using hedge::bench::ManyRobots;

// Issue 12's case: Figure 14's robots (survival 0.5 and 0.3 over 10 time units), k evenly
// spaced checkpoints in (0, 10]: r2 can reach d2 by the end, so finish orders are searched
// and the coarse-to-fine start does not apply.
hedge::Scenario Fig14Horizon10(int k) {
  hedge::Scenario s = TwoRobots(k);
  s.name = fmt::format("fig14-h10-k{}", k);
  s.checkpoints.clear();
  for (int j = 1; j <= k; ++j) s.checkpoints.push_back(10.0 * j / k);
  s.robots[0].failure_rate = -std::log(0.5) / 10.0;
  s.robots[1].failure_rate = -std::log(0.3) / 10.0;
  return s;
}

// A random two-robot scenario (seeded by `serial`): 2-4 destinations, random speeds, rates,
// rewards, time cost and horizon; odd serials may reach destinations early.
hedge::Scenario RandomTwoRobots(int serial, int k) {
  std::mt19937 rng(serial);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto uniform = [&](double lo, double hi) { return lo + (hi - lo) * unit(rng); };
  hedge::Scenario s;
  s.name = fmt::format("random-{}", serial);
  s.time_cost = uniform(0.3, 2.0);
  const double horizon = uniform(2.0, 12.0);
  for (int j = 1; j <= k; ++j) s.checkpoints.push_back(horizon * j / k);
  for (int i = 0; i < 2; ++i) {
    s.robots.push_back({fmt::format("r{}", i + 1),
                        {uniform(-8, 8), uniform(6, 16)},
                        uniform(0.5, 2.0),
                        -std::log(uniform(0.2, 0.95)) / horizon});
  }
  const int m = 2 + serial % 3;
  const double y = serial % 2 ? uniform(-4, 4) : uniform(-4, 4) - 3 * horizon;
  for (int d = 0; d < m; ++d) {
    s.destinations.push_back(
        {fmt::format("d{}", d + 1), {uniform(-14, 14), y + uniform(-2, 2)}, uniform(5, 25)});
  }
  return s;
}

// Issue 20's second family (serial s of size n x k): robots among 2 + s % 5 destinations (2-6),
// many within reach before the horizon (early finishes), rewards from 1 to 25 against a time
// cost of 0.5-2 with robots_may_idle (so a robot whose best trip loses stays put), evenly spaced
// checkpoints over a horizon of 4-10, survival over the horizon 0.2-0.95, speeds 0.5-2.
hedge::Scenario RandomFamily(int n, int k, int serial) {
  std::mt19937 rng(1000 * n + 10 * k + serial);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto uniform = [&](double lo, double hi) { return lo + (hi - lo) * unit(rng); };
  hedge::Scenario s;
  s.name = fmt::format("family-n{}-k{}-{}", n, k, serial);
  s.time_cost = uniform(0.5, 2.0);
  s.robots_may_idle = true;
  const double horizon = uniform(4.0, 10.0);
  for (int j = 1; j <= k; ++j) s.checkpoints.push_back(horizon * j / k);
  for (int i = 0; i < n; ++i) {
    s.robots.push_back({fmt::format("r{}", i + 1),
                        {uniform(-12, 12), uniform(-3, 8)},
                        uniform(0.5, 2.0),
                        -std::log(uniform(0.2, 0.95)) / horizon});
  }
  const int m = 2 + serial % 5;
  for (int d = 0; d < m; ++d) {
    s.destinations.push_back(
        {fmt::format("d{}", d + 1), {uniform(-14, 14), uniform(-4, 4)}, uniform(1, 25)});
  }
  return s;
}

void Report(benchmark::State& state, const hedge::Plan& plan) {
  state.counters["tree_nodes"] = plan.tree.num_nodes();
  state.counters["decision_nodes"] = plan.summary.num_decision_nodes;
  state.counters["iterations"] = plan.summary.iterations;
  state.counters["solves"] = plan.summary.num_continuous_solves;
  // Solves that hit max_lbfgs_iterations: where the random family's iterations go (a waypoint
  // whose best place is a destination is a kink that L-BFGS creeps toward, docs/benchmarks.md).
  state.counters["unconverged"] = plan.summary.num_unconverged_solves;
  state.counters["expected_reward"] = plan.evaluation.expected_reward;
}

// The old exhaustive search over lone-survivor choices (every combination in every start).
hedge::Planner::Options Exhaustive() {
  hedge::Planner::Options options;
  options.max_enumerated_choices = 4096;
  options.max_lone_search_outcomes = 0;
  options.max_seconds = 0.0;
  return options;
}

template <typename Make>
void PlanEach(benchmark::State& state, const Make& make, const hedge::Planner& planner) {
  const hedge::Scenario s = make(static_cast<int>(state.range(0)));
  hedge::Plan plan;
  for (auto _ : state) {
    plan = planner.Solve(s);
    benchmark::DoNotOptimize(plan);
  }
  Report(state, plan);
}

void BM_PlanFig14Horizon10(benchmark::State& state) {
  PlanEach(state, Fig14Horizon10, hedge::Planner());
}
// Issue 20's two(k) targets: every k <= 64 under 25 ms, k = 1024 under 20 ms. The CPU column
// counts every thread (the starts run in parallel), so it is the figure a loaded machine does
// not inflate much.
BENCHMARK(BM_PlanFig14Horizon10)
    ->DenseRange(1, 64)
    ->Arg(128)
    ->Arg(1024)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime();

// Before: the same scenarios with the old exhaustive search (k <= 12: 2^12 solves per robot
// and round at k = 12).
void BM_PlanFig14Horizon10Exhaustive(benchmark::State& state) {
  PlanEach(state, Fig14Horizon10, hedge::Planner(Exhaustive()));
}
BENCHMARK(BM_PlanFig14Horizon10Exhaustive)
    ->DenseRange(1, 12)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

// Random two-robot scenarios: 16 serials at each k of 1, 2, 4, 8, 16, 40; the time is per plan.
void BM_PlanRandomTwoRobots(benchmark::State& state) {
  const int k = static_cast<int>(state.range(0));
  std::vector<hedge::Scenario> scenarios;
  for (int serial = 0; serial < 16; ++serial) scenarios.push_back(RandomTwoRobots(serial, k));
  const hedge::Planner planner;
  double worst = 0.0;
  for (auto _ : state) {
    for (const hedge::Scenario& s : scenarios) {
      const hedge::Plan plan = planner.Solve(s);
      worst = std::max(worst, plan.summary.total_seconds);
      benchmark::DoNotOptimize(plan);
    }
  }
  state.SetItemsProcessed(state.iterations() * scenarios.size());
  state.counters["worst_ms"] = 1e3 * worst;
}
BENCHMARK(BM_PlanRandomTwoRobots)
    ->Arg(1)
    ->Arg(2)
    ->Arg(4)
    ->Arg(8)
    ->Arg(16)
    ->Arg(40)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

void BM_PlanTwoRobots(benchmark::State& state) {
  const hedge::Scenario s = TwoRobots(static_cast<int>(state.range(0)));
  const hedge::Planner planner;
  hedge::Plan plan;
  for (auto _ : state) {
    plan = planner.Solve(s);
    benchmark::DoNotOptimize(plan);
  }
  Report(state, plan);
}
BENCHMARK(BM_PlanTwoRobots)->DenseRange(1, 64)->Arg(128)->Arg(1024)->Unit(benchmark::kMillisecond);

void BM_PlanManyRobots(benchmark::State& state) {
  const hedge::Scenario s =
      ManyRobots(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  const hedge::Planner planner;
  hedge::Plan plan;
  for (auto _ : state) {
    plan = planner.Solve(s);
    benchmark::DoNotOptimize(plan);
  }
  Report(state, plan);
}
// n = 3 up to 6 checkpoints, 4 up to 4, 5 up to 3 (issue 12's sweep).
BENCHMARK(BM_PlanManyRobots)
    ->ArgsProduct({{3}, {1, 2, 3, 4, 5, 6}})
    ->ArgsProduct({{4}, {1, 2, 3, 4}})
    ->ArgsProduct({{5}, {1, 2, 3}})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

// Issue 20's table: 7-14 robots x 1 checkpoint, 8 and 10 x 2, 6 x 3, 6 x 4, 5 x 5, 3 x 40
// (targets: 12 x 1 under 2 s, 14 x 1 under 10 s, 8 and 10 x 2, 6 x 4 and 5 x 5 under 5 s,
// 3 x 40 under 2 s), for the benchmark family and the random one.
void Issue20Sizes(benchmark::internal::Benchmark* b) {
  for (const auto& [n, k] : {std::pair{7, 1},
                             {8, 1},
                             {10, 1},
                             {12, 1},
                             {14, 1},
                             {8, 2},
                             {10, 2},
                             {6, 3},
                             {6, 4},
                             {5, 5},
                             {3, 40}}) {
    b->Args({n, k});
  }
  // One plan of each, timed in the whole process's CPU (the starts run on both threads).
  b->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->Iterations(1);
}

// Minutes in all: run it with --benchmark_filter=Issue20.
BENCHMARK(BM_PlanManyRobots)->Name("BM_PlanManyRobotsIssue20")->Apply(Issue20Sizes);

// Issue 20's sizes on RandomFamily: five scenarios a size (2, 3, 4, 5 and 6 destinations), one
// plan each; the time is the five's, `slowest` the slowest one's CPU seconds (the whole
// process's, as for the other issue-20 cases). Tens of CPU minutes in all (6 x 3 alone about
// 70 s): --benchmark_filter=Family.
void PlanRandomFamily(benchmark::State& state, std::optional<bool> interior_point) {
  const int n = static_cast<int>(state.range(0)), k = static_cast<int>(state.range(1));
  std::vector<hedge::Scenario> scenarios;
  for (int serial = 0; serial < 5; ++serial) scenarios.push_back(RandomFamily(n, k, serial));
  // No time limit: with the default 60 s (wall) the slow missions stopped early under load, so
  // the counts and CPU times depended on the machine's load (6 x 3: 98,948 solves in a loaded
  // run against 162,922 to the end).
  hedge::Planner::Options options;
  options.max_seconds = 0.0;
  options.interior_point = interior_point;
  const hedge::Planner planner(options);
  double slowest = 0.0, solves = 0.0, iterations = 0.0, unconverged = 0.0, decision_nodes = 0.0;
  double rewards = 0.0;
  for (auto _ : state) {
    for (const hedge::Scenario& s : scenarios) {
      const std::clock_t start = std::clock();
      const hedge::Plan plan = planner.Solve(s);
      benchmark::DoNotOptimize(plan);
      slowest = std::max(slowest, static_cast<double>(std::clock() - start) / CLOCKS_PER_SEC);
      solves += plan.summary.num_continuous_solves;
      iterations += plan.summary.iterations;
      unconverged += plan.summary.num_unconverged_solves;
      decision_nodes = std::max(decision_nodes, 1.0 * plan.summary.num_decision_nodes);
      rewards += plan.evaluation.expected_reward;
    }
  }
  state.counters["slowest_cpu_s"] = slowest;
  state.counters["expected_rewards"] = rewards;  // the five's sum, to compare plans by
  state.counters["solves"] = solves;
  state.counters["iterations"] = iterations;
  state.counters["unconverged"] = unconverged;
  state.counters["max_decision_nodes"] = decision_nodes;
}
void BM_PlanRandomFamily(benchmark::State& state) { PlanRandomFamily(state, std::nullopt); }
BENCHMARK(BM_PlanRandomFamily)->Apply(Issue20Sizes);
// The same with L-BFGS alone (Options::interior_point = false; the default uses the
// interior-point solve for these teams: docs/benchmarks.md, "Issue 20, session 15").
void BM_PlanRandomFamilyLbfgs(benchmark::State& state) { PlanRandomFamily(state, false); }
BENCHMARK(BM_PlanRandomFamilyLbfgs)->Apply(Issue20Sizes);

// One exact evaluation with gradient, per tree node.
void BM_EvaluateWithGradient(benchmark::State& state) {
  const hedge::Scenario s = TwoRobots(static_cast<int>(state.range(0)));
  const auto [tree, policy] = hedge::StraightPolicy(s, {0, 1});
  for (auto _ : state) {
    benchmark::DoNotOptimize(hedge::ExpectedRewardAndGradient(s, tree, policy).value);
  }
  state.counters["tree_nodes"] = tree.num_nodes();
  state.SetItemsProcessed(state.iterations() * tree.num_nodes());
}
BENCHMARK(BM_EvaluateWithGradient)->RangeMultiplier(4)->Range(1, 1024);

}  // namespace

BENCHMARK_MAIN();

// Solve time as the number of checkpoints k and robots n grow, and the evaluator's cost.
// Run: build/bench/hedge_bench   (Release build)
#include <cmath>
#include <string>

#include <benchmark/benchmark.h>

#include "hedge/belief_tree.h"
#include "hedge/evaluate.h"
#include "hedge/planner.h"

namespace {

// Figure 14's two robots with k evenly spaced checkpoints in (0, 6].
hedge::Scenario TwoRobots(int k) {
  hedge::Scenario s;
  s.name = "fig14-k" + std::to_string(k);
  for (int j = 1; j <= k; ++j) s.checkpoints.push_back(6.0 * j / k);
  s.robots = {{"r1", {0.0, 10.0}, 1.0, std::log(2.0) / 6.0},
              {"r2", {10.0, 10.0}, 1.0, std::log(10.0 / 3.0) / 6.0}};
  s.destinations = {{"d1", {-10.0, 0.0}, 10.0}, {"d2", {10.0, 0.0}, 15.0}};
  return s;
}

// n robots spread along y = 12 above n destinations on y = 0, k checkpoints in (0, 6].
hedge::Scenario ManyRobots(int n, int k) {
  hedge::Scenario s;
  s.name = "n" + std::to_string(n) + "-k" + std::to_string(k);
  for (int j = 1; j <= k; ++j) s.checkpoints.push_back(6.0 * j / k);
  for (int i = 0; i < n; ++i) {
    s.robots.push_back({"r" + std::to_string(i + 1), {7.0 * i, 12.0}, 1.0, 0.05 + 0.03 * i});
    s.destinations.push_back({"d" + std::to_string(i + 1), {9.0 * i - 4.0, 0.0}, 10.0 + 2.5 * i});
  }
  return s;
}

void Report(benchmark::State& state, const hedge::Plan& plan) {
  state.counters["tree_nodes"] = plan.tree.num_nodes();
  state.counters["decision_nodes"] = plan.summary.num_decision_nodes;
  state.counters["iterations"] = plan.summary.iterations;
  state.counters["expected_reward"] = plan.evaluation.expected_reward;
}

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
BENCHMARK(BM_PlanTwoRobots)->RangeMultiplier(2)->Range(1, 1024)->Unit(benchmark::kMillisecond);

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
BENCHMARK(BM_PlanManyRobots)
    ->ArgsProduct({{2, 3, 4, 5}, {1, 2, 3, 4}})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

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

// The approximate method and the bound on large teams (docs/benchmarks.md "Approximate method
// and bound"): one decision for the whole team at the start (the root's orders) for 20, 50 and
// 100 robots with as many destinations and 3-5 checkpoints, and the clairvoyant bound.
// Run: build/bench/hedge_bench --benchmark_filter='Approximate|UpperBound'
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <string>

#include "hedge/approximate.h"
#include "hedge/bound.h"
#include "hedge/mission.h"

namespace {

// Issue 19's field trial: n robots in a row above a row of n destinations, robot i and
// destination i near x = 4 i (jittered by up to 6 either way, so that neighbours compete),
// robots at y 14-22 and destinations at y -2..2, k checkpoints evenly spaced in (0, 12],
// speeds 0.8-1.2, each robot surviving the whole window with probability 0.4-0.95, rewards
// 10-30, c = 1. Seeded by n and k: the same team every run.
hedge::Scenario FieldTrial(int n, int k) {
  std::mt19937 rng(1000 * n + k);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto uniform = [&](double lo, double hi) { return lo + (hi - lo) * unit(rng); };
  hedge::Scenario s;
  s.name = "field-n" + std::to_string(n) + "-k" + std::to_string(k);
  const double horizon = 12.0;
  for (int j = 1; j <= k; ++j) s.checkpoints.push_back(horizon * j / k);
  for (int i = 0; i < n; ++i) {
    const double rate = -std::log(uniform(0.4, 0.95)) / horizon;
    s.robots.push_back({"r" + std::to_string(i + 1), {4.0 * i + uniform(-6, 6), uniform(14, 22)},
                        uniform(0.8, 1.2), rate});
    s.destinations.push_back({"d" + std::to_string(i + 1),
                              {4.0 * i + uniform(-6, 6), uniform(-2, 2)}, uniform(10, 30)});
  }
  return s;
}

// One Next() at the start: every robot's orders until tau_1.
void BM_ApproximateRootDecision(benchmark::State& state) {
  const hedge::Scenario s =
      FieldTrial(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  const hedge::ApproximatePolicy policy(s);
  const hedge::MissionState start = hedge::InitialState(s);
  double expected = 0.0;
  for (auto _ : state) {
    const hedge::Orders orders = policy.Next(start);
    expected = orders.expected_reward;
    benchmark::DoNotOptimize(orders);
  }
  state.counters["expected"] = expected;
  state.counters["groups"] = static_cast<double>(policy.Groups(start).size());
}
BENCHMARK(BM_ApproximateRootDecision)
    ->ArgsProduct({{20, 50, 100}, {3, 5}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The bound with its defaults (sampled past 2^16 failure patterns: 1,000 trials).
void BM_UpperBound(benchmark::State& state) {
  const hedge::Scenario s =
      FieldTrial(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  hedge::Bound bound;
  for (auto _ : state) {
    bound = hedge::UpperBound(s);
    benchmark::DoNotOptimize(bound);
  }
  state.counters["bound"] = bound.value;
  state.counters["se"] = bound.standard_error;
  state.counters["no_failure"] = bound.no_failure_value;
}
BENCHMARK(BM_UpperBound)
    ->ArgsProduct({{20, 50, 100}, {3, 5}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

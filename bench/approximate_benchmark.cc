// The approximate method and the bound on large teams (docs/benchmarks.md "Approximate method
// and bound"): one decision for the whole team at the start (the root's orders) for 20, 50 and
// 100 robots with as many destinations and 3-5 checkpoints, and the clairvoyant bound.
// Run: build/bench/hedge_bench --benchmark_filter='Approximate|UpperBound'
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <string>

#include "hedge/approximate.h"
#include "hedge/bound.h"
#include "hedge/mission.h"

#include "field_trial.h"

namespace {

// One Next() at the start: every robot's orders until tau_1, by a fresh policy each time (its
// group plans are remembered, so a second Next of the same state would cost nothing).
void BM_ApproximateRootDecision(benchmark::State& state) {
  const hedge::Scenario s =
      hedge::bench::FieldTrial(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  const hedge::MissionState start = hedge::InitialState(s);
  double expected = 0.0;
  std::int64_t group_plans = 0;
  for (auto _ : state) {
    const hedge::ApproximatePolicy policy(s);
    const hedge::Orders orders = policy.Next(start);
    expected = orders.expected_reward;
    group_plans = policy.group_plans();
    benchmark::DoNotOptimize(orders);
  }
  state.counters["expected"] = expected;
  state.counters["group_plans"] = static_cast<double>(group_plans);
  state.counters["groups"] = static_cast<double>(hedge::ApproximatePolicy(s).Groups(start).size());
}
BENCHMARK(BM_ApproximateRootDecision)
    ->ArgsProduct({{20, 50, 100}, {3, 5}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The bound with its defaults (sampled past 2^16 failure patterns: 1,000 trials).
void BM_UpperBound(benchmark::State& state) {
  const hedge::Scenario s =
      hedge::bench::FieldTrial(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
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

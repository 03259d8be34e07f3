// The checkpoint-schedule search (hedge::ScheduleOptimizer, default options) end to end: two
// robots with K = 2 and K = 8 checkpoints (the K = 8 search solves every count below on the
// way), three robots with K = 3. Targets (issue 11): under 1 s, 10 s and 30 s.
// Run: build/bench/hedge_bench --benchmark_filter=Schedule   (Release build)
#include <ctime>
#include <string>

#include <benchmark/benchmark.h>

#include "hedge/scenario.h"
#include "hedge/schedule.h"

namespace {

const char* const kScenarios[] = {"thesis_fig14.yaml", "three_robots.yaml"};

// range(0): scenario index, range(1): K. One search per iteration.
void BM_ScheduleSearch(benchmark::State& state) {
  const hedge::Scenario scenario =
      hedge::LoadScenarioFile(std::string(HEDGE_SCENARIO_DIR) + "/" + kScenarios[state.range(0)]);
  hedge::ScheduleOptimizer::Options options;
  options.checkpoints = static_cast<int>(state.range(1));
  const hedge::ScheduleOptimizer optimizer(options);
  hedge::ScheduleOptimizer::Result result;
  // Process CPU time over all threads: what the search costs even on a shared machine.
  const std::clock_t cpu_start = std::clock();
  for (auto _ : state) {
    result = optimizer.Optimize(scenario);
    benchmark::DoNotOptimize(result);
  }
  const double cpu_seconds = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  state.SetLabel(kScenarios[state.range(0)]);
  state.counters["cpu_seconds"] = cpu_seconds / static_cast<double>(state.iterations());
  state.counters["planner_solves"] = static_cast<double>(result.summary.evaluations);
  state.counters["expected_reward"] = result.best.expected_reward;
}
BENCHMARK(BM_ScheduleSearch)
    ->Args({0, 2})
    ->Args({0, 8})
    ->Args({1, 3})
    ->ArgNames({"scenario", "K"})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

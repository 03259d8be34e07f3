// Simulator throughput (trials per second) on the thesis' two-robot missions, by thread count.
// Run: build/bench/hedge_bench --benchmark_filter=Simulate   (Release build)
#include <cstdint>
#include <ctime>
#include <map>
#include <string>

#include <benchmark/benchmark.h>

#include "hedge/baselines.h"
#include "hedge/io/scenario_file.h"
#include "hedge/planner.h"
#include "hedge/scenario.h"
#include "hedge/simulate.h"

namespace {

const char* const kScenarios[] = {"thesis_exp1.yaml", "thesis_fig14.yaml"};

// Planned once per scenario: the benchmark measures trials, not planning.
const hedge::Simulator& PlannedSimulator(int index) {
  static std::map<int, hedge::Simulator> cache;
  auto it = cache.find(index);
  if (it == cache.end()) {
    const hedge::Scenario s =
        hedge::LoadScenarioFile(std::string(HEDGE_SCENARIO_DIR) + "/" + kScenarios[index]);
    const hedge::Plan plan = hedge::Planner().Solve(s);
    it = cache.emplace(index, hedge::Simulator(s, plan.tree, plan.policy)).first;
  }
  return it->second;
}

// range(0): scenario index, range(1): threads. Each iteration is one Run of 2^23 trials.
void BM_SimulatePlan(benchmark::State& state) {
  const hedge::Simulator& simulator = PlannedSimulator(static_cast<int>(state.range(0)));
  hedge::Simulator::Options options;
  options.trials = std::int64_t{1} << 23;
  options.threads = static_cast<int>(state.range(1));
  options.running_average_points = 0;
  hedge::SimulationSummary summary;
  // Process CPU time over all threads: trials per CPU second is the per-core speed even when
  // other work shares the machine (items_per_second is wall-clock).
  const std::clock_t cpu_start = std::clock();
  for (auto _ : state) {
    summary = simulator.Run(options);
    benchmark::DoNotOptimize(summary);
  }
  const double cpu_seconds = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  state.SetLabel(kScenarios[state.range(0)]);
  state.SetItemsProcessed(state.iterations() * options.trials);
  state.counters["trials_per_cpu_second"] =
      static_cast<double>(state.iterations() * options.trials) / cpu_seconds;
  state.counters["threads"] = static_cast<double>(summary.threads);
  state.counters["mean"] = summary.mean;
}
BENCHMARK(BM_SimulatePlan)
    ->ArgsProduct({{0, 1}, {1, 2}})
    ->ArgNames({"scenario", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// One trial on the calling thread, the per-trial cost without threads or reduction.
void BM_SimulateOneTrial(benchmark::State& state) {
  const hedge::Simulator& simulator = PlannedSimulator(static_cast<int>(state.range(0)));
  std::int64_t trial = 0;
  double total = 0.0;
  for (auto _ : state) {
    total += simulator.Trial(1, trial++);
    benchmark::ClobberMemory();
  }
  // Reported, so the trials cannot be optimised away (DoNotOptimize on a lone double
  // miscompiles with this GCC).
  state.counters["mean"] = total / static_cast<double>(state.iterations());
  state.SetLabel(kScenarios[state.range(0)]);
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SimulateOneTrial)->Arg(0)->Arg(1)->ArgName("scenario");

}  // namespace

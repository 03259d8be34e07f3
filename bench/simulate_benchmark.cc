// Simulator throughput (trials per second) on the thesis' two-robot missions, by thread count.
// Run: build/bench/hedge_bench --benchmark_filter=Simulate   (Release build)
#include <cstdint>
#include <ctime>
#include <map>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "hedge/approximate.h"
#include "hedge/baselines.h"
#include "hedge/bound.h"
#include "hedge/online_baselines.h"
#include "hedge/online_simulate.h"
#include "hedge/io/scenario_file.h"
#include "hedge/planner.h"
#include "hedge/scenario.h"
#include "hedge/simulate.h"

#include "field_trial.h"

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
  options.num_threads = static_cast<int>(state.range(1));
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
  state.counters["threads"] = static_cast<double>(summary.num_threads);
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

// Online Monte Carlo (docs/benchmarks.md "Online Monte Carlo"): trials of the approximate
// policy decided at every checkpoint of every trial, on the field trials of issue 19. range(0):
// robots, range(1): checkpoints, range(2): trials, range(3): 1 = the policy remembers its group
// plans (ApproximatePolicy::Options::max_cached_group_plans), 0 = it does not (the method before
// that cache: the same orders, each state's groups planned afresh); 2 threads. One iteration:
// the decisions are remembered across iterations (the cache is the simulator's), so a second one
// would not be the same work. "group_plans" counts the exact group plans computed.
void BM_OnlineApproximate(benchmark::State& state) {
  const hedge::Scenario s =
      hedge::bench::FieldTrial(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  hedge::ApproximatePolicy::Options policy_options;
  if (state.range(3) == 0) policy_options.max_cached_group_plans = 0;
  const hedge::ApproximatePolicy policy(s, policy_options);
  hedge::Simulator::Options options;
  options.trials = state.range(2);
  options.num_threads = 2;
  options.seed = 1;
  options.running_average_points = 0;
  hedge::SimulationSummary summary;
  std::int64_t decisions = 0;
  for (auto _ : state) {
    const hedge::OnlineSimulator simulator(s, policy);
    summary = simulator.Run(options);
    decisions = simulator.policy_calls();
  }
  state.counters["mean"] = summary.mean;
  state.counters["se"] = summary.standard_error;
  state.counters["decisions"] = static_cast<double>(decisions);
  state.counters["group_plans"] = static_cast<double>(policy.group_plans());
  state.SetItemsProcessed(state.iterations() * options.trials);
}
BENCHMARK(BM_OnlineApproximate)
    ->Args({20, 3, 1000, 1})
    ->Args({20, 3, 1000, 0})
    ->Args({20, 3, 100, 1})
    ->Args({20, 3, 100, 0})
    ->ArgNames({"robots", "checkpoints", "trials", "cache"})
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();

// The paired comparison: approximate, reactive and fixed on the same trials (common random
// numbers), each difference with its paired standard error, and each policy's gap to the
// bound. Counters only: the numbers of docs/benchmarks.md's table.
void BM_OnlineComparison(benchmark::State& state) {
  const hedge::Scenario s =
      hedge::bench::FieldTrial(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  const std::int64_t trials = state.range(2);
  const hedge::ApproximatePolicy approximate(s);
  const hedge::ReactiveMissionPolicy reactive(s);
  const hedge::FixedMissionPolicy fixed(s);
  std::vector<double> a, r, f;
  hedge::Bound bound;
  for (auto _ : state) {
    a = hedge::OnlineSimulator(s, approximate).Rewards(1, 0, trials, 2);
    r = hedge::OnlineSimulator(s, reactive).Rewards(1, 0, trials, 2);
    f = hedge::OnlineSimulator(s, fixed).Rewards(1, 0, trials, 2);
    bound = hedge::UpperBound(s);
  }
  auto mean = [](const std::vector<double>& x) {
    double sum = 0.0;
    for (double v : x) sum += v;
    return sum / static_cast<double>(x.size());
  };
  const hedge::PairedDifference vs_reactive = hedge::Paired(a, r);
  const hedge::PairedDifference vs_fixed = hedge::Paired(a, f);
  state.counters["approximate"] = mean(a);
  state.counters["approximate_se"] =
      hedge::Paired(a, std::vector<double>(a.size(), 0.0)).standard_error;
  state.counters["reactive"] = mean(r);
  state.counters["fixed"] = mean(f);
  state.counters["minus_reactive"] = vs_reactive.mean;
  state.counters["minus_reactive_se"] = vs_reactive.standard_error;
  state.counters["minus_fixed"] = vs_fixed.mean;
  state.counters["minus_fixed_se"] = vs_fixed.standard_error;
  state.counters["bound"] = bound.value;
  state.counters["bound_se"] = bound.standard_error;
}
BENCHMARK(BM_OnlineComparison)
    ->Args({20, 3, 200})
    ->Args({50, 3, 100})
    ->Args({100, 3, 50})
    ->ArgNames({"robots", "checkpoints", "trials"})
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();

}  // namespace

// hedge simulate: Monte Carlo runs of a plan or a baseline against the exact expected reward
// of the same policy; with --method approximate, the approximate policy (or reactive, fixed)
// decided online at every checkpoint of every trial, compared with the baselines on the same
// failure times and with the upper bound.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <thread>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "hedge/io/failure_times.h"
#include "hedge/io/json.h"
#include "hedge/io/names.h"
#include "hedge/mission.h"
#include "hedge/online_baselines.h"
#include "hedge/online_simulate.h"
#include "interrupt.h"
#include "simulation_common.h"

namespace hedge::cli {
namespace {

using FailureTimes = std::vector<std::vector<double>>;

// The trials of one online policy: sampled (seed, trials) or the given failure times.
struct OnlineRun {
  std::string name;
  std::vector<double> rewards;
  SimulationSummary summary;
};

// `trials`, when given, replaces args' (the baselines run on the trials the main run did);
// `stoppable` runs sampled trials with Ctrl-C's token: stopped, the summary covers the leading
// trials done.
OnlineRun RunOnline(const Scenario& scenario, const std::string& name, const MissionPolicy& policy,
                    const SimulationArguments& args, const FailureTimes& failure_times,
                    const std::string& trace_file, std::optional<std::int64_t> trials = {},
                    bool stoppable = false) {
  const OnlineSimulator simulator(scenario, policy);
  Simulator::Options options = WithRunningAverage(args);
  if (trials) options.trials = *trials;
  OnlineRun run;
  run.name = name;
  const auto start = std::chrono::steady_clock::now();
  if (!trace_file.empty()) {
    const std::vector<TrialTrace> traces =
        failure_times.empty()
            ? simulator.Traces(options.seed, 0, options.trials, options.num_threads)
            : simulator.Traces(failure_times, options.num_threads);
    std::string lines;
    for (const TrialTrace& trace : traces) {
      run.rewards.push_back(trace.reward);
      lines += TraceJsonLine(scenario, trace);
      lines += '\n';
    }
    WriteFileAtomically(trace_file, lines);
  } else {
    const StopCondition stop = stoppable ? InterruptStop() : StopCondition();
    run.rewards = failure_times.empty() ? simulator.Rewards(options.seed, 0, options.trials,
                                                            options.num_threads, stop)
                                        : simulator.Rewards(failure_times, options.num_threads);
  }
  const auto done = static_cast<std::int64_t>(run.rewards.size());
  if (failure_times.empty() && done < options.trials) {
    run.summary = SummariseRewards(run.rewards, options);
    run.summary.requested_trials = options.trials;
    run.summary.termination = SimulationTermination::kCancelled;
    run.summary.message =
        fmt::format("cancelled after {} of {} trials online", done, options.trials);
    // One online trial can take seconds: a stop may come before the first ended.
    fmt::print(stderr, "hedge: interrupted after {:.2f} s of {}'s trials; {}\n",
               std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(),
               name,
               done > 0 ? fmt::format("the summary covers the {} that ran", done)
                        : std::string("none had ended, so the summary has none"));
  } else if (failure_times.empty()) {
    run.summary = Simulator::SummariseAsRun(options, run.rewards);
    run.summary.message = fmt::format("{} trials online", run.rewards.size());
  } else {
    Simulator::Options replay = options;
    replay.seed = 0;
    run.summary = SummariseRewards(run.rewards, replay);
  }
  run.summary.num_threads =
      options.num_threads > 0 ? options.num_threads
                              : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  run.summary.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  run.summary.trials_per_second =
      run.summary.seconds > 0.0 ? static_cast<double>(run.rewards.size()) / run.summary.seconds
                                : 0.0;
  return run;
}

// The trace of a tree policy (a plan or a baseline): the same trials walked online with the
// tree looked up (exact positions: the walk's are the plan's own waypoints).
void TraceTreePolicy(const Scenario& scenario, const NamedPolicy& named,
                     const SimulationArguments& args, const FailureTimes& failure_times) {
  PlanPolicy::Options lookup;
  lookup.position_tolerance = 0.0;
  lookup.method = named.name;
  const PlanPolicy policy(scenario, named.policy_tree.tree, named.policy_tree.policy, lookup);
  RunOnline(scenario, named.name, policy, args, failure_times, args.trace);
}

nlohmann::json SummaryJson(const SimulationSummary& s) {
  return {{"trials", s.trials},
          {"mean", s.mean},
          {"standard_error", Number(s.standard_error)},
          {"standard_deviation", Number(s.standard_deviation)},
          {"ci95", {Number(s.ci95[0]), Number(s.ci95[1])}}};
}

// The --json summary of one run, the same keys for both methods (docs/cli.md); `exact` and `z`
// are null when there is no belief tree to evaluate.
nlohmann::json RunJson(const Scenario& scenario, const std::string& policy, std::string_view method,
                       const std::string& reason, const SimulationSummary& s,
                       const SimulationArguments& args, const FailureTimes& failure_times,
                       std::optional<double> exact, std::optional<double> z) {
  nlohmann::json out = SummaryJson(s);
  out["scenario"] = scenario.name;
  out["policy"] = policy;
  out["method"] = method;
  out["method_reason"] = reason;
  out["seed"] = failure_times.empty() ? nlohmann::json(s.seed) : nlohmann::json(nullptr);
  out["failure_times"] =
      failure_times.empty() ? nlohmann::json(nullptr) : nlohmann::json(args.failure_times_file);
  out["num_threads"] = s.num_threads;
  out["exact_expected_reward"] = exact ? nlohmann::json(*exact) : nlohmann::json(nullptr);
  out["z"] = z ? Number(*z) : nlohmann::json(nullptr);
  out["termination"] = ToString(s.termination);
  out["seconds"] = s.seconds;
  out["trials_per_second"] = s.trials_per_second;
  return out;
}

void WriteRunningAverage(const std::string& path, const SimulationSummary& s) {
  if (path.empty()) return;
  std::string csv = "trial,mean\n";
  for (const auto& point : s.running_average)
    csv += fmt::format("{},{:.17g}\n", point.trial, point.mean);
  WriteFileAtomically(path, csv);
}

// --method approximate: the policy online, then reactive and fixed on the same trials.
// The online policy `--policy` names for --method approximate, and its printed name.
std::unique_ptr<MissionPolicy> OnlinePolicy(const Scenario& scenario,
                                            const SimulationArguments& args, std::string& name) {
  if (args.policy == "plan") {
    name = "approximate";
    return MakeApproximatePolicy(scenario);
  }
  Baseline baseline;
  try {
    baseline = ParseBaseline(scenario, args.policy);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(fmt::format("--policy {}: {}", args.policy, e.what()));
  }
  name = BaselineName(scenario, baseline);
  try {
    return MakeOnlineBaseline(scenario, baseline);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(
        fmt::format("--policy {} with --method approximate: {}", args.policy, e.what()));
  }
}

// An online run, with the baselines on the very same trials and the bound when compared.
struct OnlineComparison {
  std::string name;
  OnlineRun main;
  std::vector<OnlineRun> others;
  std::optional<BoundReport> bound;
};

void PrintOnlineJson(const Scenario& scenario, const SimulationArguments& args,
                     const FailureTimes& failure_times, const std::string& reason,
                     const OnlineComparison& run) {
  const SimulationSummary& s = run.main.summary;
  nlohmann::json out = RunJson(scenario, run.name, "approximate", reason, s, args, failure_times,
                               std::nullopt, std::nullopt);
  if (const auto& bound = run.bound) {
    out["bound"] = {{"value", bound->value},
                    {"method", bound->method},
                    {"confidence", bound->confidence ? nlohmann::json(*bound->confidence)
                                                     : nlohmann::json(nullptr)}};
    out["gap_to_bound"] = bound->value - s.mean;
  }
  if (!run.others.empty()) {
    nlohmann::json comparison = nlohmann::json::array();
    for (const OnlineRun& other : run.others) {
      const PairedDifference paired = Paired(run.main.rewards, other.rewards);
      nlohmann::json row = SummaryJson(other.summary);
      row["policy"] = other.name;
      row["difference"] = paired.mean;
      row["difference_standard_error"] = Number(paired.standard_error);
      if (run.bound) row["gap_to_bound"] = run.bound->value - other.summary.mean;
      comparison.push_back(std::move(row));
    }
    out["comparison"] = std::move(comparison);
  }
  PrintJson(out);
}

void PrintOnlineText(const Scenario& scenario, const SimulationArguments& args,
                     const FailureTimes& failure_times, const std::string& reason,
                     const OnlineComparison& run) {
  const SimulationSummary& s = run.main.summary;
  const std::optional<BoundReport>& bound = run.bound;
  if (failure_times.empty()) {
    fmt::print(
        "Simulated {} online under policy {} (method {}): {} trials, seed {}, "
        "{} threads\n",
        scenario.name.empty() ? "(unnamed)" : scenario.name, run.name, reason, s.trials, s.seed,
        s.num_threads);
  } else {
    fmt::print(
        "Replayed {} online under policy {} (method {}): {} trials of failure "
        "times from {}\n",
        scenario.name.empty() ? "(unnamed)" : scenario.name, run.name, reason, s.trials,
        args.failure_times_file);
  }
  fmt::print("  mean                    {}\n", Text(s.mean, 6));
  fmt::print("  standard error          {}\n", Text(s.standard_error, 6));
  fmt::print("  95% interval            [{}, {}]\n", Text(s.ci95[0], 6), Text(s.ci95[1], 6));
  fmt::print("  exact expected reward   not computed (no belief tree)\n");
  if (bound) {
    fmt::print(
        "  upper bound             {:.6f} ({}{}), gap {}\n", bound->value, bound->method,
        bound->confidence ? fmt::format(", {:.0f}% confidence", 100 * *bound->confidence) : "",
        Text(bound->value - s.mean, 6));
  }
  fmt::print("  {:.3f} s, {:.4g} trials/s\n", s.seconds, s.trials_per_second);
  if (!run.others.empty()) {
    fmt::print("Paired with the baselines on the same failure times ({} trials):\n", s.trials);
    fmt::print("  {:<10} {:>12} {:>14} {:>10}{}\n", "policy", "mean", "approx - it", "paired se",
               bound ? fmt::format(" {:>12}", "gap to bound") : "");
    for (const OnlineRun& other : run.others) {
      const PairedDifference paired = Paired(run.main.rewards, other.rewards);
      fmt::print("  {:<10} {:>12.6f} {:>14.6f} {:>10}{}\n", other.name, other.summary.mean,
                 paired.mean, Text(paired.standard_error, 6),
                 bound ? fmt::format(" {:>12.6f}", bound->value - other.summary.mean) : "");
    }
  }
  if (!args.trace.empty()) fmt::print("  trace ({} trials) written to {}\n", s.trials, args.trace);
}

int RunApproximate(const Scenario& scenario, const SimulationArguments& args,
                   const FailureTimes& failure_times, const std::string& reason) {
  OnlineComparison run;
  const std::unique_ptr<MissionPolicy> policy = OnlinePolicy(scenario, args, run.name);
  // Ctrl-C stops the sampled trials (not a trace or given failure times, which are written or
  // compared whole).
  run.main = RunOnline(scenario, run.name, *policy, args, failure_times, args.trace, {},
                       /*stoppable=*/true);
  WriteRunningAverage(args.running_average, run.main.summary);
  // Common random numbers: the baselines on the very same trials (those the run did; none when
  // it was stopped before its first trial ended).
  if (args.policy == "plan" && args.compare) {
    for (const BaselineKind kind : {BaselineKind::kReactive, BaselineKind::kFixed}) {
      if (run.main.rewards.empty()) break;
      const auto baseline = MakeOnlineBaseline(scenario, {.kind = kind});
      run.others.push_back(RunOnline(scenario, std::string(ToString(kind)), *baseline, args,
                                     failure_times, "",
                                     static_cast<std::int64_t>(run.main.rewards.size())));
    }
    run.bound = ComputeBound(scenario);
  }
  if (args.json) {
    PrintOnlineJson(scenario, args, failure_times, reason, run);
  } else {
    PrintOnlineText(scenario, args, failure_times, reason, run);
  }
  return ExitStatus();
}

int RunSimulate(const SimulationArguments& args) {
  // Ctrl-C from the start: before the plan it cancels the plan's token at once.
  InterruptToken();
  std::optional<Plan> saved;
  if (!args.plan_file.empty()) saved = ReadPlanJsonFile(args.plan_file);
  const Scenario scenario = saved ? saved->scenario : LoadScenarioFile(args.file);
  // Read before simulating: a bad file fails fast, and names its line.
  const FailureTimes failure_times = args.failure_times_file.empty()
                                         ? FailureTimes{}
                                         : ReadFailureTimesFile(args.failure_times_file, scenario);
  const SimulationMethod method = ChooseSimulationMethod(scenario, args, saved.has_value());
  if (method.approximate) {
    fmt::print(stderr, "hedge simulate: method {}\n", method.reason);
    return RunApproximate(scenario, args, failure_times, method.reason);
  }
  const NamedPolicy named =
      saved && args.policy == "plan"
          ? NamedPolicy{"plan", {std::move(saved->tree), std::move(saved->policy)}}
          : MakePolicy(scenario, args.policy, args.planner, saved ? &*saved : nullptr);
  const Scored scored = Score(scenario, named, WithRunningAverage(args), failure_times);
  if (!args.trace.empty()) TraceTreePolicy(scenario, named, args, failure_times);
  const SimulationSummary& s = scored.summary;
  if (!args.plot.empty()) Plot(args.plot, scenario, {&scored}, args.figure);
  WriteRunningAverage(args.running_average, s);
  if (args.json) {
    const nlohmann::json out = RunJson(scenario, scored.name, "exact", method.reason, s, args,
                                       failure_times, scored.exact, scored.z);
    PrintJson(out);
    return ExitStatus();
  }
  if (failure_times.empty()) {
    fmt::print("Simulated {} under policy {}: {}, seed {}, {}\n",
               scenario.name.empty() ? "(unnamed)" : scenario.name, scored.name,
               Counted(s.trials, "trial"), s.seed, Counted(s.num_threads, "thread"));
  } else {
    fmt::print("Replayed {} under policy {}: {} of failure times from {}\n",
               scenario.name.empty() ? "(unnamed)" : scenario.name, scored.name,
               Counted(s.trials, "trial"), args.failure_times_file);
  }
  fmt::print("  mean                    {:.6f}\n", s.mean);
  fmt::print("  standard error          {}\n", Text(s.standard_error, 6));
  fmt::print("  95% interval            [{}, {}]\n", Text(s.ci95[0], 6), Text(s.ci95[1], 6));
  fmt::print("  exact expected reward   {:.6f}\n", scored.exact);
  fmt::print("  z = (mean - exact)/se   {}\n", Text(scored.z, 2));
  fmt::print("  {:.3f} s, {:.2f} million trials/s\n", s.seconds, s.trials_per_second / 1e6);
  if (!args.running_average.empty()) {
    fmt::print("  running average ({} points) written to {}\n", s.running_average.size(),
               args.running_average);
  }
  if (!args.trace.empty()) fmt::print("  trace ({} trials) written to {}\n", s.trials, args.trace);
  return ExitStatus();
}

}  // namespace

Command AddSimulateCommand(CLI::App& app) {
  auto args = std::make_shared<SimulationArguments>();
  args->options.running_average_points = 0;
  CLI::App* simulate = app.add_subcommand(
      "simulate", "simulate a plan or a baseline and compare with its exact value");
  AddSimulationOptions(simulate, *args);
  simulate
      ->add_option("--policy", args->policy, fmt::format("plan or a baseline: {}", kBaselineSyntax))
      ->capture_default_str();
  // FILE or --plan (whose "input" is the scenario), not both.
  CLI::Option* plan_file =
      simulate->add_option("--plan", args->plan_file,
                           "simulate this saved plan (hedge plan --json) instead of planning");
  simulate->get_option("file")->required(false)->excludes(plan_file);
  simulate->add_option(
      "--running-average", args->running_average,
      "write the running average (CSV: trial,mean) at log-spaced points to this file");
  simulate->add_option("--failure-times", args->failure_times_file,
                       "replay these failure times (CSV: trial,robot,time; empty or inf: "
                       "survives) instead of sampling");
  simulate->add_option("--trace", args->trace,
                       "write every trial (JSON lines: checkpoints with positions, completions "
                       "with their reports) to this file");
  simulate
      ->add_option("--method", args->method,
                   "exact (the belief tree), approximate (decided online at every "
                   "checkpoint of every trial) or auto")
      ->capture_default_str()
      ->check(CLI::IsMember({"exact", "approximate", "auto"}));
  simulate->add_flag("!--no-compare", args->compare,
                     "approximate: skip the paired comparison with reactive and fixed and the "
                     "bound");
  return [simulate, args]() -> int {
    if (!*simulate) return -1;
    if (!args->figure.Usable()) return kExitUsage;
    if (args->file.empty() == args->plan_file.empty()) return MissingScenario("simulate");
    return Guarded(args->plan_file.empty() ? args->file : args->plan_file,
                   [&] { return RunSimulate(*args); });
  };
}

}  // namespace hedge::cli

// hedge simulate: Monte Carlo runs of a plan or a baseline against the exact expected reward
// of the same policy.
#include <memory>
#include <optional>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "hedge/io/failure_times.h"
#include "hedge/io/json.h"
#include "simulation_common.h"

namespace hedge::cli {
namespace {

int RunSimulate(const SimulationArguments& args) {
  std::optional<Plan> saved;
  if (!args.plan_file.empty()) saved = ReadPlanJsonFile(args.plan_file);
  const Scenario scenario = saved ? saved->scenario : LoadScenarioFile(args.file);
  const NamedPolicy named = saved && args.policy == "plan"
                                ? NamedPolicy{"plan", {std::move(saved->tree), std::move(saved->policy)}}
                                : MakePolicy(scenario, args.policy, saved ? &*saved : nullptr);
  // Read before simulating: a bad file fails fast, and names its line.
  const std::vector<std::vector<double>> failure_times =
      args.failure_times_file.empty() ? std::vector<std::vector<double>>{}
                                      : ReadFailureTimesFile(args.failure_times_file, scenario);
  const Scored scored = Score(scenario, named, WithRunningAverage(args), failure_times);
  const SimulationSummary& s = scored.summary;
  if (!args.plot.empty()) Plot(args.plot, scenario, {&scored});
  if (!args.running_average.empty()) {
    std::string csv = "trial,mean\n";
    for (const auto& point : s.running_average) csv += fmt::format("{},{:.17g}\n", point.trial, point.mean);
    WriteFileAtomically(args.running_average, csv);
  }
  if (args.json) {
    const nlohmann::json out = {{"scenario", scenario.name},
                                {"policy", scored.name},
                                {"trials", s.trials},
                                {"seed", failure_times.empty() ? nlohmann::json(s.seed) : nlohmann::json(nullptr)},
                                {"failure_times", failure_times.empty() ? nlohmann::json(nullptr)
                                                                        : nlohmann::json(args.failure_times_file)},
                                {"threads", s.threads},
                                {"mean", s.mean},
                                {"standard_error", Number(s.standard_error)},
                                {"standard_deviation", Number(s.standard_deviation)},
                                {"ci95", {Number(s.ci95[0]), Number(s.ci95[1])}},
                                {"exact_expected_reward", scored.exact},
                                {"z", Number(scored.z)},
                                {"termination", ToString(s.termination)},
                                {"seconds", s.seconds},
                                {"trials_per_second", s.trials_per_second}};
    PrintJson(out);
    return kExitOk;
  }
  if (failure_times.empty()) {
    fmt::print("Simulated {} under policy {}: {} trials, seed {}, {} threads\n",
               scenario.name.empty() ? "(unnamed)" : scenario.name, scored.name, s.trials, s.seed,
               s.threads);
  } else {
    fmt::print("Replayed {} under policy {}: {} trials of failure times from {}\n",
               scenario.name.empty() ? "(unnamed)" : scenario.name, scored.name, s.trials,
               args.failure_times_file);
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
  return kExitOk;
}

}  // namespace

Command AddSimulateCommand(CLI::App& app) {
  auto args = std::make_shared<SimulationArguments>();
  args->options.running_average_points = 0;
  CLI::App* simulate =
      app.add_subcommand("simulate", "simulate a plan or a baseline and compare with its exact value");
  AddSimulationOptions(simulate, *args);
  simulate->add_option("--policy", args->policy, fmt::format("plan or a baseline: {}", kBaselineSyntax))->capture_default_str();
  // FILE or --plan (whose "input" is the scenario), not both.
  CLI::Option* plan_file = simulate->add_option(
      "--plan", args->plan_file, "simulate this saved plan (hedge plan --json) instead of planning");
  simulate->get_option("file")->required(false)->excludes(plan_file);
  simulate->add_option("--failure-times", args->failure_times_file,
                       "replay these failure times (CSV: trial,robot,time; empty or inf: "
                       "survives) instead of sampling");
  simulate->add_option("--running-average", args->running_average,
                       "write the running average (CSV: trial,mean) at log-spaced points to this file");
  return [simulate, args]() -> int {
    if (!*simulate) return -1;
    if (args->file.empty() == args->plan_file.empty()) return MissingScenario("simulate");
    return Guarded(args->plan_file.empty() ? args->file : args->plan_file,
                   [&] { return RunSimulate(*args); });
  };
}

}  // namespace hedge::cli

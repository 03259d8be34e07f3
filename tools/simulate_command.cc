// hedge simulate / hedge compare: Monte Carlo runs of a plan or a baseline against the exact
// expected reward of the same policy.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include "cli_common.h"
#include "progress_bar.h"
#include "hedge/render/render.h"
#include "hedge/baselines.h"
#include "hedge/evaluate.h"
#include "hedge/planner.h"
#include "hedge/simulate.h"

namespace hedge::cli {
namespace {


// A policy with its tree, by its CLI name.
struct NamedPolicy {
  std::string name;
  PolicyTree policy_tree;
};

NamedPolicy MakePolicy(const Scenario& scenario, const std::string& text) {
  if (text == "plan") {
    Plan plan = Planner().Solve(scenario);
    return {"plan", {std::move(plan.tree), std::move(plan.policy)}};
  }
  try {
    const Baseline baseline = ParseBaseline(scenario, text);
    return {BaselineName(scenario, baseline), BuildBaseline(scenario, baseline)};
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(fmt::format("--policy {}: {}", text, e.what()));
  }
}

// (mean - exact) / standard error; 0 or +-infinity when the standard error is 0 (a policy
// whose reward never varies).
double ZScore(double mean, double exact, double standard_error) {
  if (standard_error > 0.0) return (mean - exact) / standard_error;
  const double difference = mean - exact;
  if (std::abs(difference) <= 1e-9 * std::max(1.0, std::abs(exact))) return 0.0;
  return std::copysign(INFINITY, difference);
}

struct SimulationArguments {
  std::string file;
  std::string plan_file;  // --plan: a saved `hedge plan --json`, used instead of planning
  std::string policy = "plan";
  Simulator::Options options;
  bool json = false;
  std::string running_average;
  std::string plot;
  // With --plot: the policies whose curves are drawn (empty: all).
  std::vector<std::string> plot_policies;
};

// Simulates one policy and scores it exactly.
struct Scored {
  std::string name;
  double exact = 0.0;
  SimulationSummary summary;
  double z = 0.0;
};

Scored Score(const Scenario& scenario, const NamedPolicy& named, const Simulator::Options& base) {
  Scored scored;
  scored.name = named.name;
  const PolicyTree& pt = named.policy_tree;
  scored.exact = Evaluate(scenario, pt.tree, pt.policy).expected_reward;
  Simulator::Options options = base;
  ProgressBar bar(fmt::format("simulating {}", named.name));
  options.progress = bar.Callback();
  scored.summary = Simulator(scenario, pt.tree, pt.policy).Run(options);
  scored.z = ZScore(scored.summary.mean, scored.exact, scored.summary.standard_error);
  return scored;
}

// The thesis' Figures 6, 8, 10: each policy's running average against the trials, with its
// exact expected reward as a line and its standard error band; only `chosen` ones if any.
void Plot(const std::string& path, const Scenario& scenario, const std::vector<const Scored*>& rows,
          const std::vector<std::string>& chosen) {
  for (const std::string& name : chosen) {
    if (std::none_of(rows.begin(), rows.end(), [&](const Scored* row) { return row->name == name; })) {
      std::string known;
      for (const Scored* row : rows) known += (known.empty() ? "" : ", ") + row->name;
      throw std::invalid_argument(
          fmt::format("--policies: no policy named '{}' was simulated (have: {})", name, known));
    }
  }
  std::vector<ConvergenceSeries> series;
  for (const Scored* row : rows) {
    if (!chosen.empty() && std::find(chosen.begin(), chosen.end(), row->name) == chosen.end()) continue;
    ConvergenceSeries one;
    one.label = row->name;
    one.exact = row->exact;
    one.standard_deviation = row->summary.standard_deviation;
    for (const auto& point : row->summary.running_average) one.points.push_back({point.trial, point.mean});
    series.push_back(std::move(one));
  }
  RenderOptions options;
  options.title = fmt::format("{}: Monte Carlo convergence", scenario.name.empty() ? "scenario" : scenario.name);
  RenderConvergence(series, options, path);
}

// Running averages are needed for a plot or a CSV; a bad plot path fails before simulating.
Simulator::Options WithRunningAverage(const SimulationArguments& args) {
  if (!args.plot.empty()) ImageFormatFromPath(args.plot);
  Simulator::Options options = args.options;
  if ((!args.running_average.empty() || !args.plot.empty()) && options.running_average_points == 0) {
    options.running_average_points = 100;
  }
  return options;
}

nlohmann::json Number(double value) {
  // JSON has no infinity: null says "undefined" to readers.
  return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr);
}

int RunSimulate(const SimulationArguments& args) {
  std::optional<Plan> saved;
  if (!args.plan_file.empty()) saved = ReadPlanJsonFile(args.plan_file);
  const Scenario scenario = saved ? saved->scenario : LoadScenarioFile(args.file);
  const NamedPolicy named = saved && args.policy == "plan"
                                ? NamedPolicy{"plan", {std::move(saved->tree), std::move(saved->policy)}}
                                : MakePolicy(scenario, args.policy);
  const Scored scored = Score(scenario, named, WithRunningAverage(args));
  const SimulationSummary& s = scored.summary;
  if (!args.plot.empty()) Plot(args.plot, scenario, {&scored}, args.plot_policies);
  if (!args.running_average.empty()) {
    std::string csv = "trial,mean\n";
    for (const auto& point : s.running_average) csv += fmt::format("{},{:.17g}\n", point.trial, point.mean);
    WriteFileAtomically(args.running_average, csv);
  }
  if (args.json) {
    const nlohmann::json out = {{"scenario", scenario.name},
                                {"policy", scored.name},
                                {"trials", s.trials},
                                {"seed", s.seed},
                                {"threads", s.threads},
                                {"mean", s.mean},
                                {"standard_error", s.standard_error},
                                {"standard_deviation", s.standard_deviation},
                                {"ci95", {s.ci95[0], s.ci95[1]}},
                                {"exact_expected_reward", scored.exact},
                                {"z", Number(scored.z)},
                                {"termination", ToString(s.termination)},
                                {"seconds", s.seconds},
                                {"trials_per_second", s.trials_per_second}};
    PrintJson(out);
    return kExitOk;
  }
  fmt::print("Simulated {} under policy {}: {} trials, seed {}, {} threads\n",
             scenario.name.empty() ? "(unnamed)" : scenario.name, scored.name, s.trials, s.seed,
             s.threads);
  fmt::print("  mean                    {:.6f}\n", s.mean);
  fmt::print("  standard error          {:.6f}\n", s.standard_error);
  fmt::print("  95% interval            [{:.6f}, {:.6f}]\n", s.ci95[0], s.ci95[1]);
  fmt::print("  exact expected reward   {:.6f}\n", scored.exact);
  fmt::print("  z = (mean - exact)/se   {:.2f}\n", scored.z);
  fmt::print("  {:.3f} s, {:.2f} million trials/s\n", s.seconds, s.trials_per_second / 1e6);
  if (!args.running_average.empty()) {
    fmt::print("  running average ({} points) written to {}\n", s.running_average.size(),
               args.running_average);
  }
  return kExitOk;
}

int RunCompare(const SimulationArguments& args) {
  const Scenario scenario = LoadScenarioFile(args.file);
  const Simulator::Options options = WithRunningAverage(args);
  std::vector<Scored> rows;
  rows.push_back(Score(scenario, MakePolicy(scenario, "plan"), options));
  for (const Baseline& baseline : StandardBaselines(scenario)) {
    rows.push_back(Score(scenario, {BaselineName(scenario, baseline), BuildBaseline(scenario, baseline)},
                         options));
  }
  if (!args.plot.empty()) {
    std::vector<const Scored*> plotted;
    for (const Scored& row : rows) plotted.push_back(&row);
    Plot(args.plot, scenario, plotted, args.plot_policies);
  }
  double reactive = 0.0;
  for (const Scored& row : rows) {
    if (row.name == "reactive") reactive = row.exact;
  }
  if (args.json) {
    nlohmann::json policies = nlohmann::json::array();
    for (const Scored& row : rows) {
      const SimulationSummary& s = row.summary;
      policies.push_back({{"policy", row.name},
                          {"exact_expected_reward", row.exact},
                          {"mean", s.mean},
                          {"standard_error", s.standard_error},
                          {"ci95", {s.ci95[0], s.ci95[1]}},
                          {"z", Number(row.z)},
                          {"gain_over_reactive", row.exact - reactive}});
    }
    const nlohmann::json out = {{"scenario", scenario.name},
                                {"trials", rows.front().summary.trials},
                                {"seed", args.options.seed},
                                {"threads", rows.front().summary.threads},
                                {"policies", policies}};
    PrintJson(out);
    return kExitOk;
  }
  fmt::print("Policies on {}: {} trials each, seed {} (every policy sees the same failures)\n\n",
             scenario.name.empty() ? "(unnamed)" : scenario.name, rows.front().summary.trials,
             args.options.seed);
  std::size_t width = 8;
  for (const Scored& row : rows) width = std::max(width, row.name.size());
  fmt::print("  {:<{}}  {:>11}  {:>24}  {:>6}  {:>18}\n", "policy", width, "exact", "simulated +- se",
             "z", "gain over reactive");
  for (const Scored& row : rows) {
    // Rounding noise between equal policies prints as 0, not -0.000000.
    const double gain = row.exact - reactive;
    const double shown = std::abs(gain) <= 1e-9 * (1.0 + std::abs(reactive)) ? 0.0 : gain;
    fmt::print("  {:<{}}  {:>11.6f}  {:>24}  {:>6.2f}  {:>+18.6f}\n", row.name, width, row.exact,
               fmt::format("{:.6f} +- {:.6f}", row.summary.mean, row.summary.standard_error), row.z,
               shown);
  }
  return kExitOk;
}

void AddSimulationOptions(CLI::App* command, SimulationArguments& args) {
  command->add_option("file", args.file, "scenario YAML file")->required();
  command->add_option("--trials", args.options.trials, "independent trials")
      ->capture_default_str()
      ->transform(WholeNumber())
      ->check(CLI::Range(std::int64_t{1}, Simulator::kMaxTrials));
  command->add_option("--seed", args.options.seed,
                      "random seed: the same seed gives the same numbers on any thread count")
      ->capture_default_str();
  command->add_option("--threads", args.options.threads, "worker threads (0: all hardware threads)")
      ->capture_default_str()
      ->check(CLI::Range(0, 1024));
  command->add_flag("--json", args.json, "print JSON on stdout");
  command->add_option("--plot", args.plot,
                      "draw the running average against the trials (thesis Figs. 6, 8, 10) to an "
                      ".svg, .png or .pdf file");
  command->add_option("--policies", args.plot_policies,
                      "with --plot: draw only these policies' curves (names as printed, comma-separated)")
      ->delimiter(',');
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
  simulate->add_option("--running-average", args->running_average,
                       "write the running average (CSV: trial,mean) at log-spaced points to this file");
  return [simulate, args]() -> int {
    if (!*simulate) return -1;
    if (args->file.empty() == args->plan_file.empty()) return MissingScenario("simulate");
    return Guarded(args->plan_file.empty() ? args->file : args->plan_file,
                   [&] { return RunSimulate(*args); });
  };
}

Command AddCompareCommand(CLI::App& app) {
  auto args = std::make_shared<SimulationArguments>();
  args->options.running_average_points = 0;
  CLI::App* compare = app.add_subcommand(
      "compare", "the plan against the baselines: exact and simulated reward, gain over reactive");
  AddSimulationOptions(compare, *args);
  return [compare, args]() -> int {
    if (!*compare) return -1;
    return Guarded(args->file, [&] { return RunCompare(*args); });
  };
}

}  // namespace hedge::cli

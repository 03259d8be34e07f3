// hedge compare: the plan against the baselines (docs/model.md "Comparison strategies"),
// each scored exactly and simulated on the same failures.
#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "hedge/approximate.h"
#include "hedge/bound.h"
#include "hedge/evaluate.h"
#include "hedge/io/json.h"
#include "interrupt.h"
#include "planning.h"
#include "plan_text.h"
#include "simulation_common.h"

namespace hedge::cli {
namespace {

// The planner options of the toward rows: they share --max-seconds equally, so that compare
// stays within about twice it (the plan's and theirs) and the trials, however many rows it has.
Planner::Options TowardShare(const Scenario& scenario, const SimulationArguments& args,
                             const std::vector<Baseline>& standard) {
  int towards = 0;
  if (args.policies.empty()) {
    for (const Baseline& baseline : standard) towards += baseline.kind == BaselineKind::kToward;
  } else {
    for (const std::string& text : args.policies) {
      if (text == "plan") continue;
      try {
        towards += ParseBaseline(scenario, text).kind == BaselineKind::kToward;
      } catch (const std::invalid_argument&) {
        // MakePolicy names the bad policy when it comes to it.
      }
    }
  }
  Planner::Options shared = args.planner;
  if (towards > 1) shared.max_seconds /= towards;
  return shared;
}

// The rows: the plan and the standard baselines, or the --policies, each scored exactly and
// simulated on the same failures.
std::vector<Scored> ScoreRows(const Scenario& scenario, const SimulationArguments& args,
                              const Plan& plan, const Simulator::Options& options) {
  std::vector<Scored> rows;
  const std::vector<Baseline> standard = StandardBaselines(scenario);
  const Planner::Options shared = TowardShare(scenario, args, standard);
  if (!args.policies.empty()) {
    for (const std::string& text : args.policies)
      rows.push_back(Score(scenario, MakePolicy(scenario, text, shared, &plan), options));
    return rows;
  }
  // The plan is also a start for the toward baselines' optimisation of the other robots.
  const PolicyTree plan_tree{plan.tree, plan.policy};
  rows.push_back(Score(scenario, {"plan", plan_tree}, options));
  for (const Baseline& baseline : standard) {
    rows.push_back(
        Score(scenario,
              {BaselineName(scenario, baseline),
               BuildBaselineWithinLimit(scenario, baseline, shared.max_seconds, &plan_tree)},
              options));
  }
  return rows;
}

// The reactive baseline's exact value, the gains' reference: its row's, or computed.
double ReactiveValue(const Scenario& scenario, const std::vector<Scored>& rows) {
  const auto reactive_row = std::find_if(rows.begin(), rows.end(),
                                         [](const Scored& row) { return row.name == "reactive"; });
  if (reactive_row != rows.end()) return reactive_row->exact;
  const PolicyTree pt = ReactivePolicy(scenario);
  return Evaluate(scenario, pt.tree, pt.policy).expected_reward;
}

int RunCompare(const SimulationArguments& args, const std::string& method) {
  // Ctrl-C from the start: before the plan it cancels the plan's token at once.
  InterruptToken();
  const Scenario scenario = LoadScenarioFile(args.file);
  const Simulator::Options options = WithRunningAverage(args);
  // The "plan" row is the chosen method's plan, scored exactly on its tree like the baselines.
  const MethodChoice choice = ChooseMethod(scenario, ParsePlanMethod(method), args.planner);
  fmt::print(stderr, "hedge compare: method {}\n", choice.reason);
  // Either stops at --max-seconds or Ctrl-C with the best plan so far (the approximate one's
  // unreached decision nodes follow the reactive rule).
  const Plan plan = choice.method == PlanMethod::kExact ? PlanExactly(scenario, args.planner)
                                                        : PlanApproximately(scenario, args.planner);
  ReportStop(plan);
  // The bound and the toward baselines stop too, with what they have, as in hedge plan.
  const Bound bound = UpperBound(scenario, {}, BoundStop(args.planner));
  const std::vector<Scored> rows = ScoreRows(scenario, args, plan, options);
  if (!args.plot.empty()) {
    std::vector<const Scored*> plotted;
    for (const Scored& row : rows) plotted.push_back(&row);
    Plot(args.plot, scenario, plotted, args.figure);
  }
  const double reactive = ReactiveValue(scenario, rows);
  if (args.json) {
    nlohmann::json policies = nlohmann::json::array();
    for (const Scored& row : rows) {
      const SimulationSummary& s = row.summary;
      policies.push_back({{"policy", row.name},
                          {"exact_expected_reward", row.exact},
                          {"mean", s.mean},
                          {"standard_error", Number(s.standard_error)},
                          {"ci95", {Number(s.ci95[0]), Number(s.ci95[1])}},
                          {"z", Number(row.z)},
                          {"gain_over_reactive", row.exact - reactive}});
    }
    const nlohmann::json out = {
        {"scenario", scenario.name}, {"method", ToString(choice.method)},
        {"bound", BoundJson(bound)}, {"trials", rows.front().summary.trials},
        {"seed", args.options.seed}, {"num_threads", rows.front().summary.num_threads},
        {"policies", policies}};
    PrintJson(out);
    return ExitStatus();
  }
  fmt::print("Policies on {}: {} trials each, seed {} (every policy sees the same failures)\n\n",
             scenario.name.empty() ? "(unnamed)" : scenario.name, rows.front().summary.trials,
             args.options.seed);
  std::size_t width = 8;
  for (const Scored& row : rows) width = std::max(width, row.name.size());
  fmt::print("  {:<{}}  {:>11}  {:>24}  {:>6}  {:>18}\n", "policy", width, "exact",
             "simulated +- se", "z", "gain over reactive");
  for (const Scored& row : rows) {
    // Rounding noise between equal policies prints as 0, not -0.000000.
    const double gain = row.exact - reactive;
    const double shown = std::abs(gain) <= 1e-9 * (1.0 + std::abs(reactive)) ? 0.0 : gain;
    fmt::print("  {:<{}}  {:>11.6f}  {:>24}  {:>6}  {:>+18.6f}\n", row.name, width, row.exact,
               fmt::format("{:.6f} +- {}", row.summary.mean, Text(row.summary.standard_error, 6)),
               Text(row.z, 2), shown);
  }
  fmt::print("\nplan: {} method. {}\n", ToString(choice.method),
             BoundLine(bound, plan.evaluation.expected_reward));
  return ExitStatus();
}

}  // namespace

Command AddCompareCommand(CLI::App& app) {
  auto args = std::make_shared<SimulationArguments>();
  auto method = std::make_shared<std::string>("auto");
  args->options.running_average_points = 0;
  CLI::App* compare = app.add_subcommand(
      "compare", "the plan against the baselines: exact and simulated reward, gain over reactive");
  AddSimulationOptions(compare, *args);
  compare
      ->add_option("--policies", args->policies,
                   "compare (and, with --plot, draw) only these, comma-separated: plan or a "
                   "baseline, e.g. plan,toward:r1=d1,toward:r1=d2 for the thesis' Figures 6, 8, 10")
      ->delimiter(',');
  compare
      ->add_option("--method", *method,
                   "how the plan row is planned: exact, approximate or auto (exact when the "
                   "tree and the time estimate fit)")
      ->capture_default_str()
      ->check(CLI::IsMember({"exact", "approximate", "auto"}));
  return [compare, args, method]() -> int {
    if (!*compare) return -1;
    if (!args->figure.Usable()) return kExitUsage;
    return Guarded(args->file, [&] { return RunCompare(*args, *method); });
  };
}

}  // namespace hedge::cli

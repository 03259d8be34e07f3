// Shared by hedge simulate and hedge compare (tools/simulation_common.h).
#include "simulation_common.h"

#include <cmath>
#include <cstdio>
#include <functional>

#include <fmt/format.h>
#include <unistd.h>

#include "hedge/approximate.h"
#include "hedge/bound.h"
#include "hedge/evaluate.h"
#include "interrupt.h"
#include "planning.h"
#include "progress_bar.h"
#include "hedge/render/render.h"

namespace hedge::cli {
namespace {

// (mean - exact) / standard error; undefined (NaN) without a standard error (one trial), 0 or
// +-infinity when it is 0 (a policy whose reward never varies).
double ZScore(double mean, double exact, double standard_error) {
  if (std::isnan(standard_error)) return NAN;
  if (standard_error > 0.0) return (mean - exact) / standard_error;
  const double difference = mean - exact;
  if (std::abs(difference) <= 1e-9 * std::max(1.0, std::abs(exact))) return 0.0;
  return std::copysign(INFINITY, difference);
}

}  // namespace

NamedPolicy MakePolicy(const Scenario& scenario, const std::string& text,
                       const Planner::Options& planner, const Plan* plan) {
  if (text == "plan") {
    Plan made = plan ? *plan : PlanExactly(scenario, planner);
    if (!plan) ReportStop(made);
    return {"plan", {std::move(made.tree), std::move(made.policy)}};
  }
  Baseline baseline;
  try {
    baseline = ParseBaseline(scenario, text);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(fmt::format("--policy {}: {}", text, e.what()));
  }
  if (!baseline.deprecation.empty()) fmt::print(stderr, "note: {}\n", baseline.deprecation);
  const PolicyTree plan_tree = plan ? PolicyTree{plan->tree, plan->policy} : PolicyTree{};
  return {BaselineName(scenario, baseline),
          BuildBaselineWithinLimit(scenario, baseline, planner.max_seconds,
                                   plan ? &plan_tree : nullptr)};
}

Scored Score(const Scenario& scenario, const NamedPolicy& named, const Simulator::Options& base,
             const std::vector<std::vector<double>>& failure_times) {
  Scored scored;
  scored.name = named.name;
  const PolicyTree& pt = named.policy_tree;
  scored.exact = Evaluate(scenario, pt.tree, pt.policy).expected_reward;
  Simulator::Options options = base;
  ProgressBar bar(fmt::format("simulating {}", named.name));
  // Ctrl-C ends the trials too: the summary covers those that ran, and the command exits 130.
  options.progress = [draw = bar.Callback()](std::int64_t done, std::int64_t total) {
    if (draw) draw(done, total);
    return !Interrupted();
  };
  const Simulator simulator(scenario, pt.tree, pt.policy);
  // The token too, checked before every block of trials: after a Ctrl-C that came earlier (in
  // the plan or a baseline) the run stops after its first block, not at the first progress
  // check (a tenth of a second of trials).
  scored.summary = failure_times.empty() ? simulator.Run(options, InterruptStop())
                                         : simulator.Replay(failure_times, options);
  scored.z = ZScore(scored.summary.mean, scored.exact, scored.summary.standard_error);
  return scored;
}

void Plot(const std::string& path, const Scenario& scenario, const std::vector<const Scored*>& rows,
          const FigureArguments& figure) {
  std::vector<ConvergenceSeries> series;
  for (const Scored* row : rows) {
    ConvergenceSeries one;
    one.label = row->name;
    one.exact = row->exact;
    if (std::isfinite(row->summary.standard_deviation))
      one.standard_deviation = row->summary.standard_deviation;
    for (const auto& point : row->summary.running_average)
      one.points.push_back({point.trial, point.mean});
    series.push_back(std::move(one));
  }
  const RenderOptions options = figure.Options(fmt::format(
      "{}: Monte Carlo convergence", scenario.name.empty() ? "scenario" : scenario.name));
  RenderConvergence(series, options, path);
}

Simulator::Options WithRunningAverage(const SimulationArguments& args) {
  if (!args.plot.empty()) ImageFormatFromPath(args.plot);
  Simulator::Options options = args.options;
  if ((!args.running_average.empty() || !args.plot.empty()) &&
      options.running_average_points == 0) {
    options.running_average_points = 100;
  }
  return options;
}

nlohmann::json Number(double value) {
  return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr);
}

std::string Text(double value, int decimals) {
  return std::isnan(value) ? std::string("undefined") : fmt::format("{:.{}f}", value, decimals);
}

void AddSimulationOptions(CLI::App* command, SimulationArguments& args) {
  command->add_option("file", args.file, "scenario YAML file")->required();
  command->add_option("--trials", args.options.trials, "independent trials")
      ->capture_default_str()
      ->transform(WholeNumber())
      ->check(CLI::Range(std::int64_t{1}, Simulator::kMaxTrials));
  command
      ->add_option("--seed", args.options.seed,
                   "random seed: the same seed gives the same numbers on any thread count")
      ->capture_default_str();
  command
      ->add_option("--num-threads,--threads", args.options.num_threads,
                   "worker threads (0: all hardware threads; --threads is the old spelling)")
      ->capture_default_str()
      ->check(CLI::Range(0, 1024));
  command->add_flag("--json", args.json, "print JSON on stdout");
  command->add_option("--plot", args.plot,
                      "draw the running average against the trials (thesis Figs. 6, 8, 10) to an "
                      ".svg, .png or .pdf file");
  args.figure.AddTo(command, FigureArguments::Kind::kPlot);
  AddPlanningOptions(command, args.planner,
                     "stop each optimisation (the plan, a toward baseline) after this many "
                     "seconds and go on with the best found, with a line on stderr (exit 0; 0: no "
                     "limit); refuse plans estimated far past it (the trials are --trials)");
}

// --- The approximate method's wiring (branch approx) --------------------------------------

SimulationMethod ChooseSimulationMethod(const Scenario& scenario, const SimulationArguments& args,
                                        bool have_plan) {
  if (have_plan) return {false, "a saved plan is simulated on its belief tree"};
  // approx's ChooseMethod, shared by every command: exact where the tree fits.
  const MethodChoice choice = ChooseMethod(scenario, ParsePlanMethod(args.method), args.planner);
  return {choice.method == PlanMethod::kApproximate, choice.reason};
}

std::unique_ptr<MissionPolicy> MakeApproximatePolicy(const Scenario& scenario) {
  return std::make_unique<ApproximatePolicy>(scenario);
}

BoundReport ComputeBound(const Scenario& scenario) {
  const Bound bound = UpperBound(scenario, {}, InterruptStop());
  return {bound.value, bound.method, bound.confidence};
}

}  // namespace hedge::cli

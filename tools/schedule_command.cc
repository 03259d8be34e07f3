// hedge schedule: choose when to communicate, the best checkpoint times for a scenario
// (docs/cli.md, "When to communicate").
#include <cmath>
#include <iostream>
#include <memory>
#include <string>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <nlohmann/json.hpp>

#include "cli_common.h"
#include "figure_arguments.h"
#include "hedge/render/render.h"
#include "hedge/render/schedule_figure.h"
#include "hedge/schedule.h"
#include "plan_text.h"
#include "interrupt.h"
#include "progress_bar.h"

namespace hedge::cli {
namespace {

struct ScheduleArguments {
  std::string file;
  int checkpoints = 0;
  int max_checkpoints = 0;
  double cost = 0.0;
  double horizon = 0.0;
  double min_gap = 0.0;
  double max_seconds = 0.0;
  int num_threads = 0;
  bool json = false;
  std::string figure;
  FigureArguments figure_options;  // -o's size and title
  bool horizon_given = false;
  bool max_given = false;
};

nlohmann::json ToJson(const ScheduleValue& value) {
  return {{"checkpoints", value.checkpoints}, {"expected_reward", value.expected_reward}};
}

// Seven significant digits: the search's tolerance; the JSON has them all.
std::string Times(const std::vector<double>& times) {
  std::string text;
  for (double t : times) text += fmt::format("{}{:.7g}", text.empty() ? "" : ", ", t);
  return "[" + text + "]";
}

// Bad values are exit 1 naming the value (docs/cli.md); CLI11 only checks the syntax.
void CheckValues(const ScheduleArguments& args) {
  if (!args.max_given && args.checkpoints < 1) {
    throw std::invalid_argument(fmt::format("--checkpoints {}: must be >= 1", args.checkpoints));
  }
  if (args.max_given && args.max_checkpoints < 1) {
    throw std::invalid_argument(
        fmt::format("--max-checkpoints {}: must be >= 1", args.max_checkpoints));
  }
  if (args.horizon_given && !(args.horizon > 0 && std::isfinite(args.horizon))) {
    throw std::invalid_argument(fmt::format("--horizon {}: must be > 0", args.horizon));
  }
  if (!(args.min_gap >= 0 && std::isfinite(args.min_gap))) {
    throw std::invalid_argument(fmt::format("--min-gap {}: must be >= 0", args.min_gap));
  }
  if (!(args.max_seconds >= 0 && std::isfinite(args.max_seconds))) {
    throw std::invalid_argument(
        fmt::format("--max-seconds {}: must be >= 0 (0: no limit)", args.max_seconds));
  }
  if (!std::isfinite(args.cost))
    throw std::invalid_argument(fmt::format("--cost {}: must be finite", args.cost));
}

void PrintText(const Scenario& scenario, const ScheduleOptimizer::Result& result, bool table) {
  const int count = result.best_count;
  fmt::print("Checkpoint schedule for {}: {} checkpoints, horizon {}\n",
             scenario.name.empty() ? "(unnamed)" : scenario.name, count, result.horizon);
  if (table) {
    fmt::print("\n  {:>3}  {:>12}  {:>12}  {:>14}  best schedule\n", "K", "E*_K", "net",
               "evenly spaced");
    for (const ScheduleCount& row : result.by_count) {
      fmt::print("  {:>3}  {:>12.6f}  {:>12.6f}  {:>14.6f}  {}{}\n", row.count,
                 row.best.expected_reward, row.net_reward, row.evenly_spaced.expected_reward,
                 Times(row.best.checkpoints), row.nested ? "  (nested schedule)" : "");
    }
    fmt::print("  best count: {}\n\n", count);
  }
  fmt::print("  {:<16} {:>12.6f}  {}\n", "best", result.best.expected_reward,
             Times(result.best.checkpoints));
  if (result.given) {
    fmt::print("  {:<16} {:>12.6f}  {}  (best gains {:+.6f})\n", "scenario's own",
               result.given->expected_reward, Times(result.given->checkpoints),
               result.best.expected_reward - result.given->expected_reward);
  }
  fmt::print("  {:<16} {:>12.6f}  {}  (best gains {:+.6f})\n\n", "evenly spaced",
             result.evenly_spaced.expected_reward, Times(result.evenly_spaced.checkpoints),
             result.best.expected_reward - result.evenly_spaced.expected_reward);
  PrintPlan(result.plan);
  fmt::print("\n{}\n", result.summary.BriefReport());
  if (!result.summary.message.empty()) fmt::print("  {}\n", result.summary.message);
}

void PrintJsonResult(const Scenario& scenario, const ScheduleOptimizer::Result& result,
                     bool table) {
  nlohmann::json out = {{"scenario", scenario.name},
                        {"horizon", result.horizon},
                        {"best", ToJson(result.best)},
                        {"given", result.given ? ToJson(*result.given) : nlohmann::json(nullptr)},
                        {"evenly_spaced", ToJson(result.evenly_spaced)},
                        {"best_count", result.best_count}};
  if (table) {
    nlohmann::json rows = nlohmann::json::array();
    for (const ScheduleCount& row : result.by_count) {
      rows.push_back({{"count", row.count},
                      {"checkpoints", row.best.checkpoints},
                      {"expected_reward", row.best.expected_reward},
                      {"net_reward", row.net_reward}});
    }
    out["by_count"] = rows;
  }
  if (result.best_count == 2 && !result.landscape.empty()) {
    nlohmann::json landscape = nlohmann::json::array();
    for (const auto& [tau, value] : result.landscape) landscape.push_back({tau, value});
    out["landscape"] = landscape;
  } else {
    out["landscape"] = nullptr;
  }
  out["summary"] = {{"evaluations", result.summary.evaluations},
                    {"seconds", result.summary.seconds},
                    {"termination", ToString(result.summary.termination)}};
  PrintJson(out);
}

int RunSchedule(const ScheduleArguments& args) {
  CheckValues(args);
  if (!args.figure.empty()) ImageFormatFromPath(args.figure);  // a bad extension fails first
  const Scenario scenario = LoadScenarioFile(args.file);
  ScheduleOptimizer::Options options;
  options.checkpoints = args.max_given ? 1 : args.checkpoints;
  options.max_checkpoints = args.max_checkpoints;
  options.cost = args.cost;
  options.horizon = args.horizon;
  options.min_gap = args.min_gap;
  options.max_seconds = args.max_seconds;
  options.num_threads = args.num_threads;
  // The figure draws the search's own evaluations (the K = 3 heat map is its grid), so the
  // schedule found does not depend on whether a figure is asked for.
  ProgressBar bar("searching schedules", "plans");
  if (auto callback = bar.Callback()) {
    options.progress = [callback](std::int64_t done, std::int64_t total) { callback(done, total); };
  }
  ScheduleHorizon(scenario, options.horizon);  // no checkpoints and no --horizon: exit 1
  // Ctrl-C ends the search: the best schedule so far is printed and the status is 130.
  const ScheduleOptimizer::Result result =
      ScheduleOptimizer(options).Optimize(scenario, InterruptStop());
  if (result.summary.termination == ScheduleTermination::kCancelled) {
    fmt::print(stderr, "hedge: interrupted after {:.2f} s; the schedule is the best found so far\n",
               result.summary.seconds);
  } else if (result.summary.termination == ScheduleTermination::kTimeLimit) {
    fmt::print(stderr,
               "hedge: stopped at the {:g} s limit after {:.2f} s; the schedule is the best found "
               "so far\n",
               args.max_seconds, result.summary.seconds);
  }
  const bool table = args.max_checkpoints > 0;
  if (!args.figure.empty()) {
    const ScheduleFigure kind =
        table || result.best_count < 2 || result.best_count > 3
            ? ScheduleFigure::kValueByCount
            : (result.best_count == 2 ? ScheduleFigure::kLandscape : ScheduleFigure::kHeatMap);
    RenderSchedule(result, kind, args.figure_options.Options(), args.figure, scenario.name);
  }
  if (args.json) {
    PrintJsonResult(scenario, result, table);
  } else {
    PrintText(scenario, result, table);
    FlushStandardOutput();
  }
  return Interrupted() ? kExitInterrupted : kExitOk;
}

}  // namespace

Command AddScheduleCommand(CLI::App& app) {
  auto args = std::make_shared<ScheduleArguments>();
  CLI::App* command = app.add_subcommand(
      "schedule", "choose when to communicate: the best checkpoint times and what each is worth");
  command->add_option("file", args->file, "scenario YAML file")->required();
  CLI::Option* k =
      command->add_option("--checkpoints", args->checkpoints,
                          "number of checkpoints K (the last one, the horizon, included)");
  CLI::Option* max_k =
      command->add_option("--max-checkpoints", args->max_checkpoints,
                          "optimise every count 1..K and choose the best net reward");
  k->excludes(max_k);
  command
      ->add_option("--cost", args->cost,
                   "cost of each checkpoint before the horizon (with --max-checkpoints)")
      ->needs(max_k);
  CLI::Option* horizon =
      command->add_option("--horizon", args->horizon,
                          "the last checkpoint H (default: the scenario's last checkpoint)");
  command->add_option("--min-gap", args->min_gap,
                      "minimum time between checkpoints (and before the first)");
  command->add_option("--max-seconds", args->max_seconds,
                      "stop searching after this many seconds (0: no limit)");
  command
      ->add_option(
          "--num-threads,--threads", args->num_threads,
          "concurrent planner solves (0: all hardware threads; --threads is the old spelling)")
      ->check(CLI::Range(0, 1024));
  command->add_flag("--json", args->json, "print JSON on stdout");
  command->add_option(
      "-o,--output", args->figure,
      "draw the figure (.svg, .png or .pdf): E*(tau_1) for K = 2, a heat map for K = 3, "
      "E*_K against K otherwise");
  args->figure_options.AddTo(command, FigureArguments::Kind::kPlot);
  return [command, args, k, max_k, horizon]() -> int {
    if (!*command) return -1;
    if (!args->figure_options.Usable()) return kExitUsage;
    if (k->count() == 0 && max_k->count() == 0) {
      fmt::print(stderr, "error: schedule: give --checkpoints K or --max-checkpoints K\n");
      return kExitUsage;
    }
    args->horizon_given = horizon->count() > 0;
    args->max_given = max_k->count() > 0;
    return Guarded(args->file, [&] { return RunSchedule(*args); });
  };
}

}  // namespace hedge::cli

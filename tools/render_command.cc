// hedge render: plan a scenario and draw the plan; hedge sweep: re-plan across a parameter
// range and draw (or tabulate) how the expected reward and a robot's first waypoint respond.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>

#include "cli_common.h"
#include "hedge/planner.h"
#include "hedge/render.h"
#include "hedge/sweep.h"

namespace hedge::cli {
namespace {

struct FigureArguments {
  RenderOptions options;
  bool no_hyperbola = false;
  bool no_reach_circles = false;
  Planner::Options planner;

  void AddTo(CLI::App* command) {
    command->add_option("--max-starts", planner.max_starts, "starting assignments to try per plan")
        ->capture_default_str()
        ->transform(WholeNumber())
        ->check(CLI::PositiveNumber);
    command->add_option("--width", options.width, "image width in pixels")
        ->capture_default_str()
        ->check(CLI::Range(480, 20000));
    command->add_option("--height", options.height, "image height in pixels")
        ->capture_default_str()
        ->check(CLI::Range(360, 20000));
    command->add_option("--title", options.title, "title (default: scenario and expected reward)");
    command->add_flag("--no-hyperbola", no_hyperbola,
                      "do not shade where a lone robot prefers each destination");
    command->add_flag("--no-reach-circles", no_reach_circles, "do not draw the reach circles");
  }
  RenderOptions Options() const {
    RenderOptions out = options;
    out.show_hyperbola = !no_hyperbola;
    out.show_reach_circles = !no_reach_circles;
    return out;
  }
};

struct RenderArguments {
  std::string file;
  std::string plan_file;  // --plan: a saved `hedge plan --json`, drawn without planning
  std::string output;
  FigureArguments figure;
};

int RunRender(const RenderArguments& args) {
  // Fail on a bad extension before spending time planning.
  ImageFormatFromPath(args.output);
  const Plan plan = args.plan_file.empty()
                        ? Planner(args.figure.planner).Solve(LoadScenarioFile(args.file))
                        : ReadPlanJsonFile(args.plan_file);
  const Scenario& scenario = plan.scenario;
  RenderPlan(plan, args.figure.Options(), args.output);
  fmt::print("wrote {} ({}: expected reward {:.6f}, {} decision nodes)\n", args.output,
             scenario.name, plan.evaluation.expected_reward, plan.tree.num_decision_nodes());
  return kExitOk;
}

struct SweepArguments {
  std::string file;
  std::string robot;
  std::string watch;
  std::string survival;
  std::string rate;
  std::string reward;
  std::string output;
  std::string csv;
  FigureArguments figure;
};

int RunSweep(const SweepArguments& args) {
  SweepSpec spec;
  if (!args.survival.empty()) {
    spec.parameter = SweepParameter::kSurvival;
    spec.range = ParseSweepRange(args.survival);
    spec.target = args.robot;
  } else if (!args.rate.empty()) {
    spec.parameter = SweepParameter::kFailureRate;
    spec.range = ParseSweepRange(args.rate);
    spec.target = args.robot;
  } else {
    // DEST:LO:HI:N: the destination is everything before the range's three fields.
    const std::string& text = args.reward;
    std::size_t colon = std::string::npos;
    for (int fields = 0, at = static_cast<int>(text.size()); fields < 3 && at > 0; ++fields) {
      colon = text.rfind(':', at - 1);
      if (colon == std::string::npos) break;
      at = static_cast<int>(colon);
    }
    if (colon == std::string::npos || colon == 0) {
      throw std::invalid_argument(
          fmt::format("--reward '{}': want DEST:LO:HI:N (e.g. d2:10:30:41)", text));
    }
    spec.parameter = SweepParameter::kReward;
    spec.target = text.substr(0, colon);
    spec.range = ParseSweepRange(text.substr(colon + 1));
  }
  spec.watched = args.watch;
  if (!args.output.empty()) ImageFormatFromPath(args.output);
  const Scenario scenario = LoadScenarioFile(args.file);
  const SweepResult sweep = RunSweep(scenario, spec, args.figure.planner);
  if (!args.csv.empty()) WriteFileAtomically(args.csv, ToCsv(sweep));
  if (!args.output.empty()) RenderSweep(sweep, args.figure.Options(), args.output);
  if (args.csv.empty() && args.output.empty()) {
    fmt::print("{}", ToCsv(sweep));
    return kExitOk;
  }
  const std::string& watched = scenario.robots[sweep.watched].name;
  if (sweep.jump) {
    fmt::print(
        "{}'s first waypoint jumps from ({:.4f}, {:.4f}) to ({:.4f}, {:.4f}) at {} = "
        "{:.6f} (located to within {:.1e})\n",
        watched, sweep.jump->before.x(), sweep.jump->before.y(), sweep.jump->after.x(),
        sweep.jump->after.y(), ToString(spec.parameter), 0.5 * (sweep.jump->low + sweep.jump->high),
        sweep.jump->high - sweep.jump->low);
  } else if (std::any_of(sweep.points.begin(), sweep.points.end(),
                         [](const SweepPoint& p) { return p.first_waypoint.allFinite(); })) {
    fmt::print("{}'s first waypoint moves without a jump over the range\n", watched);
  } else {
    fmt::print(
        "{} has no first waypoint: the root is not a decision node (one robot alive, or "
        "no checkpoint)\n",
        watched);
  }
  for (const std::string& path : {args.csv, args.output}) {
    if (!path.empty()) fmt::print("wrote {}\n", path);
  }
  return kExitOk;
}

}  // namespace

Command AddRenderCommand(CLI::App& app) {
  auto args = std::make_shared<RenderArguments>();
  CLI::App* render = app.add_subcommand(
      "render", "plan a scenario and draw the plan (.svg, .png or .pdf, from the extension)");
  CLI::Option* file = render->add_option("file", args->file, "scenario YAML file");
  render->add_option("--plan", args->plan_file, "draw this saved plan (hedge plan --json) instead of planning")
      ->excludes(file);
  render->add_option("-o,--output", args->output, "image to write: plan.svg, plan.png or plan.pdf")
      ->required();
  args->figure.AddTo(render);
  return [render, args]() -> int {
    if (!*render) return -1;
    if (args->file.empty() == args->plan_file.empty()) return MissingScenario("render");
    return Guarded(args->plan_file.empty() ? args->file : args->plan_file,
                   [&] { return RunRender(*args); });
  };
}

Command AddSweepCommand(CLI::App& app) {
  auto args = std::make_shared<SweepArguments>();
  CLI::App* sweep = app.add_subcommand(
      "sweep",
      "re-plan while a robot's survival probability or failure rate, or a reward, moves across "
      "a range; plot the expected reward and another robot's first waypoint");
  sweep->add_option("file", args->file, "scenario YAML file")->required();
  sweep->add_option("--robot", args->robot, "the robot whose survival or failure rate is swept");
  auto* survival = sweep->add_option(
      "--survival", args->survival,
      "LO:HI:N: the robot's probability of being alive at the last checkpoint (rate "
      "-ln(p)/tau_k; p = 0 is planned as p = 1e-9)");
  auto* rate = sweep->add_option("--rate", args->rate, "LO:HI:N: the robot's failure rate");
  auto* reward =
      sweep->add_option("--reward", args->reward, "DEST:LO:HI:N: a destination's reward");
  survival->excludes(rate)->excludes(reward);
  rate->excludes(reward);
  sweep->add_option("--watch", args->watch,
                    "robot whose first waypoint is plotted (default: the first robot other than "
                    "--robot)");
  sweep->add_option("-o,--output", args->output, "figure to write (.svg, .png or .pdf)");
  sweep->add_option("--csv", args->csv,
                    "CSV to write: parameter,expected_reward,waypoint_x,waypoint_y");
  args->figure.AddTo(sweep);
  return [sweep, survival, rate, reward, args]() -> int {
    if (!*sweep) return -1;
    if (survival->count() + rate->count() + reward->count() != 1) {
      fmt::print(stderr, "error: hedge sweep needs one of --survival, --rate or --reward\n");
      return kExitUsage;
    }
    if (reward->count() == 0 && args->robot.empty()) {
      fmt::print(stderr, "error: --survival and --rate need --robot NAME\n");
      return kExitUsage;
    }
    return Guarded(args->file, [&] { return RunSweep(*args); });
  };
}

}  // namespace hedge::cli

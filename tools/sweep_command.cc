// hedge sweep: re-plan across a parameter range and draw (or tabulate) how the expected reward
// and a robot's first waypoint respond.
#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <system_error>
#include <tuple>
#include <utility>

#include "cli_common.h"
#include "figure_arguments.h"
#include "interrupt.h"
#include "planning.h"
#include "progress_bar.h"
#include "hedge/planner.h"
#include "hedge/render/render.h"
#include "hedge/sweep.h"

namespace hedge::cli {
namespace {

struct SweepArguments {
  std::string file;
  std::string robot;
  std::string watch;
  std::string survival;
  std::string rate;
  std::string reward;
  std::string checkpoint;
  std::string output;
  std::string csv;
  bool json = false;
  FigureArguments figure;
  // max_seconds is the whole sweep's limit (--max-seconds, default none); each plan keeps the
  // planner's own default limit under it.
  Planner::Options planner;
};

// "NAME:LO:HI:N" split into NAME and the range: NAME is everything before the last three fields.
std::pair<std::string, SweepRange> SplitNamedRange(const std::string& option,
                                                   const std::string& text,
                                                   std::string_view example) {
  std::size_t colon = std::string::npos;
  for (int fields = 0, at = static_cast<int>(text.size()); fields < 3 && at > 0; ++fields) {
    colon = text.rfind(':', at - 1);
    if (colon == std::string::npos) break;
    at = static_cast<int>(colon);
  }
  if (colon == std::string::npos || colon == 0) {
    throw std::invalid_argument(fmt::format("{} '{}': want {}", option, text, example));
  }
  return {text.substr(0, colon), ParseSweepRange(text.substr(colon + 1))};
}

SweepSpec SpecFrom(const SweepArguments& args) {
  SweepSpec spec;
  if (!args.survival.empty()) {
    spec.parameter = SweepParameter::kSurvival;
    spec.range = ParseSweepRange(args.survival);
    spec.target = args.robot;
  } else if (!args.rate.empty()) {
    spec.parameter = SweepParameter::kFailureRate;
    spec.range = ParseSweepRange(args.rate);
    spec.target = args.robot;
  } else if (!args.reward.empty()) {
    spec.parameter = SweepParameter::kReward;
    std::tie(spec.target, spec.range) =
        SplitNamedRange("--reward", args.reward, "DEST:LO:HI:N (e.g. d2:10:30:41)");
  } else {
    spec.parameter = SweepParameter::kCheckpoint;
    const auto [j, range] =
        SplitNamedRange("--checkpoint", args.checkpoint, "J:LO:HI:N (e.g. 1:2:8:25)");
    int index = 0;
    const auto [end, error] = std::from_chars(j.data(), j.data() + j.size(), index);
    if (error != std::errc() || end != j.data() + j.size()) {
      throw std::invalid_argument(
          fmt::format("--checkpoint '{}': J = '{}' is not a checkpoint number (1 for tau_1, ...)",
                      args.checkpoint, j));
    }
    spec.checkpoint = index;
    spec.range = range;
  }
  spec.watched = args.watch;
  return spec;
}

// A first waypoint in the scenario's frame ([lat, lon] in a geodetic one); null when none.
nlohmann::json Point(const Frame& frame, const Eigen::Vector2d& planned) {
  if (!planned.allFinite()) return nullptr;
  const Eigen::Vector2d p = frame.FromPlane(planned);
  return {p.x(), p.y()};
}

// The sweep as one JSON document (docs/figures.md, "hedge sweep --json").
nlohmann::json SweepJson(const SweepResult& sweep) {
  const Scenario& s = sweep.scenario;
  const SweepSpec& spec = sweep.spec;
  nlohmann::json target;
  if (spec.parameter == SweepParameter::kCheckpoint) {
    target = spec.checkpoint;
  } else {
    target = spec.target;
  }
  nlohmann::json points = nlohmann::json::array();
  for (const SweepPoint& point : sweep.points) {
    points.push_back({{"parameter", point.parameter},
                      {"expected_reward", point.expected_reward},
                      {"first_waypoint", Point(s.frame, point.first_waypoint)}});
  }
  nlohmann::json jumps = nlohmann::json::array();
  for (const SweepJump& jump : sweep.jumps) {
    jumps.push_back({{"parameter", jump.parameter()},
                     {"low", jump.low},
                     {"high", jump.high},
                     {"before", Point(s.frame, jump.before)},
                     {"after", Point(s.frame, jump.after)},
                     {"distance", (jump.after - jump.before).norm()}});
  }
  return {
      {"scenario", s.name},
      {"parameter", ToString(spec.parameter)},
      {"target", target},
      {"watched", s.robots[sweep.watched].name},
      {"range", {{"low", spec.range.low}, {"high", spec.range.high}, {"count", spec.range.count}}},
      {"points", points},
      {"jumps", jumps},
      {"bisected_steps", sweep.bisected_steps}};
}

// "(x, y)" with 4 decimals, or "(lat, lon)" with 7 (a centimetre) in a geodetic frame.
std::string Compact(const Scenario& scenario, const Eigen::Vector2d& planned) {
  const Eigen::Vector2d p = scenario.frame.FromPlane(planned);
  return scenario.frame.is_geodetic() ? fmt::format("({:.7f}, {:.7f})", p.x(), p.y())
                                      : fmt::format("({:.4f}, {:.4f})", p.x(), p.y());
}

void PrintJumps(const SweepResult& sweep, std::FILE* out = stdout) {
  const std::string& watched = sweep.scenario.robots[sweep.watched].name;
  for (const SweepJump& jump : sweep.jumps) {
    fmt::print(
        out, "{}'s first waypoint jumps from {} to {} at {} = {:.6f} (located to within {:.1e})\n",
        watched, Compact(sweep.scenario, jump.before), Compact(sweep.scenario, jump.after),
        ToString(sweep.spec.parameter), jump.parameter(), jump.high - jump.low);
  }
  if (!sweep.jumps.empty()) return;
  if (std::any_of(sweep.points.begin(), sweep.points.end(),
                  [](const SweepPoint& p) { return p.first_waypoint.allFinite(); })) {
    // A stopped sweep has seen only part of the range.
    const std::string over =
        sweep.stopped == StopCondition::Reason::kNone
            ? std::string("the range")
            : fmt::format("the {} values planned before the stop", sweep.points.size());
    fmt::print(out, "{}'s first waypoint moves without a jump over {} ({} steps bisected)\n",
               watched, over, sweep.bisected_steps);
  } else {
    fmt::print(out,
               "{} has no first waypoint: the root is not a decision node (one robot alive, or "
               "no checkpoint)\n",
               watched);
  }
}

int RunSweep(const SweepArguments& args) {
  const SweepSpec spec = SpecFrom(args);
  if (!args.output.empty()) ImageFormatFromPath(args.output);
  const Scenario scenario = LoadScenarioFile(args.file);
  const double limit = args.planner.max_seconds;
  Planner::Options each = args.planner;
  each.max_seconds = Planner::Options{}.max_seconds;
  RefuseFarPastLimit(Planner(each).Estimate(scenario), limit, spec.range.count,
                     ", or sweep fewer values");
  SweepResult sweep;
  {
    ProgressBar bar("sweeping", "plans");  // on a terminal, once the sweep has taken a second
    // The limit or Ctrl-C ends the sweep within a fraction of a second (the plan under way
    // stops inside): what it has so far is written, and the status is 0 (130 after Ctrl-C).
    sweep = RunSweep(scenario, spec, each, bar.Callback(), InterruptStop(limit));
  }
  if (sweep.stopped == StopCondition::Reason::kDeadline) {
    fmt::print(stderr,
               "hedge: stopped at the {:g} s limit after {} of {} values; the sweep so far "
               "follows\n",
               limit, sweep.points.size(), spec.range.count);
  } else if (sweep.stopped == StopCondition::Reason::kCancelled) {
    fmt::print(stderr, "hedge: interrupted after {} of {} values; the sweep so far follows\n",
               sweep.points.size(), spec.range.count);
  }
  const int status = Interrupted() ? kExitInterrupted : kExitOk;
  if (!args.csv.empty()) WriteFileAtomically(args.csv, ToCsv(sweep));
  if (!args.output.empty()) RenderSweep(sweep, args.figure.Options(), args.output);
  if (args.json) {
    PrintJson(SweepJson(sweep));
    return status;
  }
  if (args.csv.empty() && args.output.empty()) {
    fmt::print("{}", ToCsv(sweep));
    // The CSV owns stdout; the jumps (what the sweep found) still reach the user.
    PrintJumps(sweep, stderr);
    return status;
  }
  PrintJumps(sweep);
  for (const std::string& path : {args.csv, args.output}) {
    if (!path.empty()) fmt::print("wrote {}\n", path);
  }
  return status;
}

}  // namespace

Command AddSweepCommand(CLI::App& app) {
  auto args = std::make_shared<SweepArguments>();
  CLI::App* sweep = app.add_subcommand(
      "sweep",
      "re-plan while a robot's survival probability or failure rate, a reward or a checkpoint "
      "time moves across a range; plot the expected reward and a robot's first waypoint");
  sweep->add_option("file", args->file, "scenario YAML file")->required();
  sweep->add_option("--robot", args->robot, "the robot whose survival or failure rate is swept");
  auto* survival = sweep->add_option(
      "--survival", args->survival,
      "LO:HI:N: the robot's probability of being alive at the last checkpoint (rate "
      "-ln(p)/tau_k; p = 0 is planned as p = 1e-9)");
  auto* rate = sweep->add_option("--rate", args->rate, "LO:HI:N: the robot's failure rate");
  auto* reward =
      sweep->add_option("--reward", args->reward, "DEST:LO:HI:N: a destination's reward");
  auto* checkpoint = sweep->add_option(
      "--checkpoint", args->checkpoint,
      "J:LO:HI:N: checkpoint J's time tau_J (every value must keep the checkpoints increasing)");
  survival->excludes(rate)->excludes(reward)->excludes(checkpoint);
  rate->excludes(reward)->excludes(checkpoint);
  reward->excludes(checkpoint);
  sweep->add_option("--watch", args->watch,
                    "robot whose first waypoint is plotted (default: the first robot other than "
                    "--robot)");
  sweep->add_option("-o,--output", args->output, "figure to write (.svg, .png or .pdf)");
  sweep->add_option("--csv", args->csv,
                    "CSV to write: parameter,expected_reward,waypoint_x,waypoint_y (waypoint_lat,"
                    "waypoint_lon in a geodetic frame)");
  sweep->add_flag("--json", args->json,
                  "print the sweep (points and jumps) as JSON on stdout instead of text");
  args->figure.AddTo(sweep);
  args->planner.max_seconds = 0.0;
  AddPlanningOptions(sweep, args->planner,
                     fmt::format("stop the whole sweep after this many seconds and write the "
                                 "values planned so far, with a line on stderr (exit 0; 0: no "
                                 "limit; each plan stops at {:g} s)",
                                 Planner::Options{}.max_seconds));
  return [sweep, survival, rate, reward, checkpoint, args]() -> int {
    if (!*sweep) return -1;
    if (!args->figure.Usable()) return kExitUsage;
    if (survival->count() + rate->count() + reward->count() + checkpoint->count() != 1) {
      fmt::print(stderr,
                 "error: hedge sweep needs one of --survival, --rate or --reward, or "
                 "--checkpoint\n");
      return kExitUsage;
    }
    if ((survival->count() + rate->count()) > 0 && args->robot.empty()) {
      fmt::print(stderr, "error: --survival and --rate need --robot NAME\n");
      return kExitUsage;
    }
    return Guarded(args->file, [&] { return RunSweep(*args); });
  };
}

}  // namespace hedge::cli

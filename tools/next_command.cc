// hedge next: the orders of every alive robot at a checkpoint of a running mission, looked up
// in a saved plan (--plan) or planned from the current state (docs/model.md "The policy at
// execution time").
#include <cerrno>
#include <cstdlib>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <nlohmann/json.hpp>

#include "cli_common.h"
#include "hedge/approximate.h"
#include "hedge/exact_policy.h"
#include "hedge/io/json.h"
#include "hedge/io/mission_state.h"
#include "hedge/io/names.h"
#include "hedge/mission.h"
#include "hedge/planner.h"

namespace hedge::cli {
namespace {

struct NextArguments {
  std::string file;
  std::string method = "auto";
  std::string plan_file;
  int at = 0;
  std::vector<std::string> alive;
  std::vector<std::string> finished;
  std::vector<std::string> closed;
  std::vector<std::string> positions;
  bool json = false;
  std::string remaining_scenario;
  double position_tolerance = PlanPolicy::Options{}.position_tolerance;
  Planner::Options options;
};

// The mission state the options describe (hedge/io/mission_state.h); given[r] says whether
// --position named robot r.
MissionState StateFromArguments(const Scenario& s, const NextArguments& args,
                                std::vector<bool>* given) {
  MissionStateText text;
  text.at = args.at;
  text.alive = args.alive;
  text.finished = args.finished;
  text.closed = args.closed;
  text.positions = args.positions;
  return ParseMissionState(s, text, given);
}

// THE place where the remaining mission is decided without a saved plan: the orders of
// `remaining` (in its own indices) by the method asked for (auto: ChooseMethod, with its
// reason on stderr).
Orders DecideRemaining(const RemainingMission& remaining, const NextArguments& args) {
  const MethodChoice choice =
      ChooseMethod(remaining.scenario, ParsePlanMethod(args.method), args.options);
  fmt::print(stderr, "hedge next: method {}\n", choice.reason);
  if (choice.method == PlanMethod::kApproximate) {
    // --max-seconds holds here as in the exact planner: the decision stops inside (0: no limit).
    return ApproximatePolicy(remaining.scenario)
        .Next(InitialState(remaining.scenario),
              StopCondition::AfterSeconds(args.options.max_seconds));
  }
  return PlanRootOrders(remaining.scenario, args.options);
}

std::string OrderText(const Scenario& s, const Order& order) {
  switch (order.kind) {
    case OrderKind::kWaypoint:
      return fmt::format("waypoint ({:.{}f}, {:.{}f})", s.frame.FromPlane(order.position).x(),
                         s.frame.is_geodetic() ? 8 : 6, s.frame.FromPlane(order.position).y(),
                         s.frame.is_geodetic() ? 8 : 6);
    case OrderKind::kFinish:
      return fmt::format("finish at {}", s.destinations[order.destination].name);
    case OrderKind::kDestination:
      return fmt::format("destination {} (route fixed)", s.destinations[order.destination].name);
    case OrderKind::kIdle:
      break;
  }
  return "idle";
}

nlohmann::json OrdersJson(const Scenario& s, const MissionState& state, const Orders& orders) {
  nlohmann::json by_robot = nlohmann::json::object();
  for (int r : state.alive) {
    const Order& order = orders.orders[r];
    nlohmann::json entry = {{"kind", ToString(order.kind)}};
    if (order.kind == OrderKind::kWaypoint) {
      const Eigen::Vector2d written = s.frame.FromPlane(order.position);
      entry["position"] = {written.x(), written.y()};
    } else if (order.destination >= 0) {
      entry["destination"] = s.destinations[order.destination].name;
    }
    by_robot[s.robots[r].name] = std::move(entry);
  }
  return {{"checkpoint", orders.checkpoint},
          {"time", orders.time},
          {"expected_reward", orders.expected_reward},
          {"method", orders.method},
          {"orders", std::move(by_robot)}};
}

int RunNext(const NextArguments& args) {
  std::optional<Plan> saved;
  if (!args.plan_file.empty()) saved = ReadPlanJsonFile(args.plan_file);
  const Scenario scenario = saved ? saved->scenario : LoadScenarioFile(args.file);
  std::vector<bool> given;
  const MissionState state = StateFromArguments(scenario, args, &given);
  if (!saved && state.checkpoint > 0) {
    for (int r : state.alive) {
      if (!given[r]) {
        throw std::invalid_argument(fmt::format(
            "--position {0}=X,Y is required: without --plan every alive robot's position is "
            "needed after the start (--at {1})",
            scenario.robots[r].name, state.checkpoint));
      }
    }
  }
  if (std::string why; !state.IsValid(scenario, &why)) throw std::invalid_argument(why);
  const RemainingMission remaining = Remaining(scenario, state);

  Orders orders;
  if (saved) {
    PlanPolicy::Options options;
    options.position_tolerance = args.position_tolerance;
    const PlanPolicy policy(scenario, std::move(saved->tree), std::move(saved->policy), options);
    orders = policy.Next(state, &given);
  } else {
    Orders local;
    local.method = "exact";
    if (!remaining.Empty()) local = DecideRemaining(remaining, args);
    orders = ToOriginal(scenario, remaining, local);
  }

  // The file first: if it cannot be written, nothing has been printed as if all went well.
  if (!args.remaining_scenario.empty()) {
    if (remaining.Empty()) {
      throw std::invalid_argument(fmt::format(
          "--remaining-scenario {}: nothing remains to plan ({})", args.remaining_scenario,
          remaining.robots.empty() ? "no robot is alive" : "every destination is closed"));
    }
    WriteFileAtomically(args.remaining_scenario, ScenarioToYaml(remaining.scenario));
  }
  if (args.json) {
    PrintJson(OrdersJson(scenario, state, orders));
    return kExitOk;
  }
  fmt::print("Orders for {} at checkpoint {} (t = {:g}), method {}:\n",
             scenario.name.empty() ? "(unnamed)" : scenario.name, orders.checkpoint, orders.time,
             orders.method);
  if (state.alive.empty()) fmt::print("  nobody is alive and unfinished\n");
  std::size_t width = 2;
  for (int r : state.alive) width = std::max(width, scenario.robots[r].name.size());
  for (int r : state.alive) {
    fmt::print("  {:<{}}  {}\n", scenario.robots[r].name, width,
               OrderText(scenario, orders.orders[r]));
  }
  fmt::print("Expected reward from here: {:.6f}\n", orders.expected_reward);
  if (!args.remaining_scenario.empty()) {
    fmt::print("Remaining mission written to {}\n", args.remaining_scenario);
  }
  FlushStandardOutput();
  return kExitOk;
}

}  // namespace

Command AddNextCommand(CLI::App& app) {
  auto args = std::make_shared<NextArguments>();
  CLI::App* next = app.add_subcommand(
      "next", "the orders of every alive robot at a checkpoint of a running mission");
  next->add_option("file", args->file, "scenario YAML file (- reads standard input)");
  CLI::Option* plan_file = next->add_option(
      "--plan", args->plan_file, "look the state up in this saved plan (hedge plan --json)");
  next->get_option("file")->excludes(plan_file);
  next->add_option("--at", args->at, "the checkpoint j (0 = the start)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  next->add_option("--alive", args->alive,
                   "robots alive and unfinished, comma-separated (- for none; default at --at 0: "
                   "every robot)")
      ->delimiter(',');
  next->add_option("--finished", args->finished,
                   "ROBOT=DESTINATION: a robot that reported finishing there (repeatable)")
      ->delimiter(',');
  next->add_option("--closed", args->closed,
                   "destinations reported completed (a finished robot's is closed anyway)")
      ->delimiter(',');
  next->add_option("--position", args->positions,
                   "ROBOT=X,Y: where an alive robot is (repeatable; default: the plan's, or the "
                   "start at --at 0)");
  next->add_flag("--json", args->json, "print the orders as JSON");
  next->add_option("--method", args->method,
                   "without --plan: exact, approximate or auto (exact when the remaining "
                   "mission's tree and time estimate fit)")
      ->capture_default_str()
      ->check(CLI::IsMember({"exact", "approximate", "auto"}));
  next->add_option("--remaining-scenario", args->remaining_scenario,
                   "also write the remaining mission as a scenario file (hedge plan reads it)");
  next->add_option("--position-tolerance", args->position_tolerance,
                   "with --plan: how far a position may be from the plan's")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  next->add_option("--max-seconds", args->options.max_seconds,
                   "without --plan: stop planning after this many seconds, take the best plan "
                   "found (0: no limit)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  next->add_option("--max-nodes", args->options.tree.max_nodes,
                   "without --plan: refuse trees with more nodes than this")
      ->capture_default_str()
      ->transform(WholeNumber())
      ->check(CLI::PositiveNumber);
  next->add_option("--max-decision-nodes", args->options.tree.max_decision_nodes,
                   "without --plan: refuse trees with more decision nodes than this")
      ->capture_default_str()
      ->transform(WholeNumber())
      ->check(CLI::PositiveNumber);
  return [next, args]() -> int {
    if (!*next) return -1;
    if (args->file.empty() == args->plan_file.empty()) return MissingScenario("next");
    return Guarded(args->plan_file.empty() ? args->file : args->plan_file,
                   [&] { return RunNext(*args); });
  };
}

}  // namespace hedge::cli

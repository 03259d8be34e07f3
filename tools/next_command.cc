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

// The index of `name` among `names`; throws naming the option, the name and the known ones.
template <typename Named>
int IndexOf(const std::vector<Named>& items, std::string_view name, std::string_view option,
            std::string_view value, std::string_view kind) {
  std::vector<std::string_view> names;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (items[i].name == name) return static_cast<int>(i);
    names.push_back(items[i].name);
  }
  const auto nearest = NearestName(name, names);
  throw std::invalid_argument(fmt::format("{} {}: unknown {} '{}'{} (the scenario has {})", option,
                                          value, kind, name,
                                          nearest ? fmt::format(", did you mean '{}'?", *nearest) : "",
                                          fmt::join(names, ", ")));
}

// "X,Y" as a point; throws naming the option's value.
Eigen::Vector2d ParsePoint(const std::string& text, const std::string& value) {
  const std::size_t comma = text.find(',');
  auto number = [&](const std::string& part) {
    char* end = nullptr;
    errno = 0;
    const double x = std::strtod(part.c_str(), &end);
    if (part.empty() || end != part.c_str() + part.size() || errno != 0 || !std::isfinite(x)) {
      throw std::invalid_argument(
          fmt::format("--position {}: '{}' is not X,Y (two finite numbers)", value, text));
    }
    return x;
  };
  if (comma == std::string::npos || text.find(',', comma + 1) != std::string::npos) {
    throw std::invalid_argument(
        fmt::format("--position {}: '{}' is not X,Y (two finite numbers)", value, text));
  }
  return {number(text.substr(0, comma)), number(text.substr(comma + 1))};
}

// "NAME=VALUE" split at the first '='; throws naming the option and the text.
std::pair<std::string, std::string> SplitAssignment(const std::string& text,
                                                    std::string_view option,
                                                    std::string_view form) {
  const std::size_t equals = text.find('=');
  if (equals == std::string::npos || equals == 0) {
    throw std::invalid_argument(fmt::format("{} {}: expected {}", option, text, form));
  }
  return {text.substr(0, equals), text.substr(equals + 1)};
}

// The mission state the options describe; given[r] says whether --position named robot r.
MissionState StateFromArguments(const Scenario& s, const NextArguments& args,
                                std::vector<bool>* given) {
  const int k = s.num_checkpoints();
  if (args.at > k) {
    throw std::invalid_argument(fmt::format("--at {}: past the last checkpoint (the scenario has "
                                            "{}: --at 0 to {})", args.at, k, k));
  }
  MissionState state;
  state.checkpoint = args.at;
  const int n = s.num_robots();
  std::vector<int> status(n, 0);  // 0 dead, 1 alive, 2 finished
  std::vector<bool> closed(s.num_destinations(), false);
  if (args.alive.empty()) {
    if (args.at != 0) {
      throw std::invalid_argument(fmt::format(
          "--at {}: give --alive (the robots alive and unfinished, or - for none)", args.at));
    }
    std::fill(status.begin(), status.end(), 1);
  }
  for (const std::string& name : args.alive) {
    if (name == "-") continue;
    const int r = IndexOf(s.robots, name, "--alive", name, "robot");
    if (status[r] == 1) throw std::invalid_argument(fmt::format("--alive {}: listed twice", name));
    status[r] = 1;
  }
  std::vector<int> finished_at(n, -1);
  for (const std::string& item : args.finished) {
    const auto [robot, destination] = SplitAssignment(item, "--finished", "ROBOT=DESTINATION");
    const int r = IndexOf(s.robots, robot, "--finished", item, "robot");
    const int d = IndexOf(s.destinations, destination, "--finished", item, "destination");
    if (status[r] == 1) {
      throw std::invalid_argument(
          fmt::format("--finished {}: {} is also in --alive (alive means unfinished)", item, robot));
    }
    if (status[r] == 2) {
      throw std::invalid_argument(fmt::format("--finished {}: {} finished twice", item, robot));
    }
    for (int other = 0; other < n; ++other) {
      if (finished_at[other] == d) {
        throw std::invalid_argument(fmt::format("--finished {}: {} was finished by {} already",
                                                item, destination, s.robots[other].name));
      }
    }
    status[r] = 2;
    finished_at[r] = d;
    closed[d] = true;  // a finished destination is closed
  }
  for (const std::string& name : args.closed) {
    closed[IndexOf(s.destinations, name, "--closed", name, "destination")] = true;
  }
  for (int r = 0; r < n; ++r) {
    if (status[r] == 1) state.alive.push_back(r);
    if (status[r] == 2) state.finished.emplace_back(r, finished_at[r]);
  }
  for (int d = 0; d < s.num_destinations(); ++d) {
    if (closed[d]) state.closed.push_back(d);
  }
  given->assign(n, false);
  for (const Robot& robot : s.robots) state.positions.push_back(robot.start);
  for (const std::string& item : args.positions) {
    const auto [robot, point] = SplitAssignment(item, "--position", "ROBOT=X,Y");
    const int r = IndexOf(s.robots, robot, "--position", item, "robot");
    if (status[r] != 1) {
      throw std::invalid_argument(
          fmt::format("--position {}: {} is not in --alive (only alive robots have positions)",
                      item, robot));
    }
    if ((*given)[r]) {
      throw std::invalid_argument(fmt::format("--position {}: {} is given twice", item, robot));
    }
    // In the scenario's frame: [lat, lon] for a geodetic one.
    const Eigen::Vector2d written = ParsePoint(point, item);
    if (std::string why; !IsValidPosition(s.frame, written, &why)) {
      throw std::invalid_argument(fmt::format("--position {}: {}", item, why));
    }
    state.positions[r] = s.frame.ToPlane(written);
    (*given)[r] = true;
  }
  return state;
}

// THE place where the remaining mission is decided without a saved plan: the orders of
// `remaining` (in its own indices) by the method asked for (auto: ChooseMethod, with its
// reason on stderr).
Orders DecideRemaining(const RemainingMission& remaining, const NextArguments& args) {
  const MethodChoice choice =
      ChooseMethod(remaining.scenario, ParsePlanMethod(args.method), args.options);
  fmt::print(stderr, "hedge next: method {}\n", choice.reason);
  if (choice.method == PlanMethod::kApproximate) {
    return ApproximatePolicy(remaining.scenario).Next(InitialState(remaining.scenario));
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
            "needed after the start (--at {1})", scenario.robots[r].name, state.checkpoint));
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

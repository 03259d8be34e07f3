// hedge plan: plan a scenario and print the plan (text, JSON, or a CSV of every leg).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <iostream>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "cli_common.h"
#include "hedge/approximate.h"
#include "hedge/bound.h"
#include "hedge/io/names.h"
#include "hedge/evaluate.h"
#include "hedge/io/json.h"
#include "hedge/planner.h"
#include "plan_text.h"
#include "interrupt.h"
#include "planning.h"

namespace hedge::cli {
namespace {

// Longer checkpoint lists are abbreviated in the header: k = 1024 must not print 1024 numbers.
constexpr int kMaxListedCheckpoints = 8;

std::string CheckpointList(const std::vector<double>& checkpoints) {
  if (checkpoints.size() <= static_cast<std::size_t>(kMaxListedCheckpoints)) {
    return fmt::format("[{}]", fmt::join(checkpoints, ", "));
  }
  const std::vector<double> head(checkpoints.begin(), checkpoints.begin() + 3);
  const std::vector<double> tail(checkpoints.end() - 2, checkpoints.end());
  return fmt::format("[{}, ..., {}] ({} checkpoints)", fmt::join(head, ", "), fmt::join(tail, ", "),
                     checkpoints.size());
}

// "r3->d1 r4->d2", or "-": the finished robots and where they finished.
std::string FinishedNames(const Scenario& s, const BeliefTree& tree, int id) {
  std::string names;
  for (int i = 0; i < s.num_robots(); ++i) {
    const int d = tree.FinishedDestination(id, i);
    if (d < 0) continue;
    if (!names.empty()) names += ' ';
    names += fmt::format("{}->{}", s.robots[i].name, s.destinations[d].name);
  }
  return names.empty() ? "-" : names;
}

std::string ClosedNames(const Scenario& s, const BeliefNode& node) {
  std::string names;
  for (int d = 0; d < s.num_destinations(); ++d) {
    if (!Contains(node.closed, d)) continue;
    if (!names.empty()) names += ' ';
    names += s.destinations[d].name;
  }
  return names.empty() ? "-" : names;
}

std::string NodeLine(const Plan& plan, const BeliefNode& node, double probability) {
  const Scenario& s = plan.scenario;
  return fmt::format(
      "  node {:<4} t = {:<6g} probability {:.6f}  alive: {}  dead: {}  finished: {}"
      "  closed: {}",
      node.id, node.time, probability, RobotNames(s, node.alive), RobotNames(s, node.dead),
      FinishedNames(s, plan.tree, node.id), ClosedNames(s, node));
}

void PrintRoute(const Scenario& s, const Route& route, std::string_view indent, std::string& out) {
  fmt::format_to(
      std::back_inserter(out),
      "{}{:<8} -> {:<8} arrives {:8.4f}  completes with probability {:6.2f}%  reward {:8.4f}\n",
      indent, s.robots[route.robot].name, s.destinations[route.destination].name, route.arrival,
      100.0 * route.completion_probability, route.reward);
}

// completion[i][d]: the chance that robot i completes destination d and is alive to report it.
// Outcomes are disjoint knowledge states, and a finisher that reports leaves the tree (it is in
// no outcome below), so the routes' chances add up.
std::vector<std::vector<double>> CompletionChances(const Plan& plan) {
  std::vector<std::vector<double>> chance(
      plan.scenario.num_robots(), std::vector<double>(plan.scenario.num_destinations(), 0.0));
  for (const auto* outcomes : {&plan.evaluation.outcomes, &plan.evaluation.finishes}) {
    for (const Outcome& outcome : *outcomes) {
      for (const Route& route : outcome.routes) {
        chance[route.robot][route.destination] += route.completion_probability;
      }
    }
  }
  return chance;
}

void PrintCompletionTable(const Plan& plan, std::string& out) {
  const Scenario& s = plan.scenario;
  const std::vector<std::vector<double>> chance = CompletionChances(plan);
  std::size_t width = 8;
  for (const Robot& r : s.robots) width = std::max(width, r.name.size());
  for (const Destination& d : s.destinations) width = std::max(width, d.name.size());
  fmt::format_to(std::back_inserter(out),
                 "\nChance that each robot completes each destination (and reports it):\n");
  fmt::format_to(std::back_inserter(out), "  {:<{}}", "robot", width);
  for (const Destination& d : s.destinations)
    fmt::format_to(std::back_inserter(out), "  {:>{}}", d.name, width);
  fmt::format_to(std::back_inserter(out), "  {:>{}}\n", "none", width);
  for (int i = 0; i < s.num_robots(); ++i) {
    fmt::format_to(std::back_inserter(out), "  {:<{}}", s.robots[i].name, width);
    double total = 0.0;
    for (int d = 0; d < s.num_destinations(); ++d) {
      fmt::format_to(std::back_inserter(out), "  {:>{}.2f}%", 100.0 * chance[i][d], width - 1);
      total += chance[i][d];
    }
    // Rounding may take the total a few ulps past 1; "none" is then 0, not -0.00.
    fmt::format_to(std::back_inserter(out), "  {:>{}.2f}%\n", 100.0 * std::max(0.0, 1.0 - total),
                   width - 1);
  }
}

}  // namespace

std::string BoundLine(const Bound& bound, double value) {
  const double gap = bound.value - value;
  return fmt::format(
      "Upper bound on any policy: {:.6f} ({}{}); gap {:.6f} ({:.2f}% of the bound)", bound.value,
      bound.method,
      bound.confidence ? fmt::format(", {:g}% confidence", 100 * *bound.confidence) : std::string(),
      gap, bound.value != 0.0 ? 100.0 * gap / std::abs(bound.value) : 0.0);
}

std::string PositionText(const Scenario& scenario, const Eigen::Vector2d& planned) {
  const Eigen::Vector2d p = scenario.frame.FromPlane(planned);
  // Geodetic: 7 decimals of a degree are about a centimetre.
  if (scenario.frame.is_geodetic()) return fmt::format("({:11.7f}, {:12.7f})", p.x(), p.y());
  return fmt::format("({:9.4f}, {:9.4f})", p.x(), p.y());
}

std::string PlanText(const Plan& plan, double min_probability) {
  std::string out;
  const Scenario& s = plan.scenario;
  const BeliefTree& tree = plan.tree;
  fmt::format_to(std::back_inserter(out), "Plan for {}: {}, {}, checkpoints {}, time cost {}{}\n",
                 s.name.empty() ? "(unnamed)" : s.name, Counted(s.num_robots(), "robot"),
                 Counted(s.num_destinations(), "destination"), CheckpointList(s.checkpoints),
                 s.time_cost, s.robots_may_idle ? ", robots may idle" : "");
  fmt::format_to(
      std::back_inserter(out), "Expected reward: {:.6f}{}\n", plan.evaluation.expected_reward,
      plan.summary.method == "exact" ? "" : fmt::format(" ({} method)", plan.summary.method));
  if (plan.bound) {
    fmt::format_to(std::back_inserter(out), "{}\n",
                   BoundLine(*plan.bound, plan.evaluation.expected_reward));
  }
  fmt::format_to(std::back_inserter(out), "\n");
  int hidden = 0;
  fmt::format_to(std::back_inserter(out),
                 "Decision nodes (where each alive robot is at the next checkpoint):\n");
  if (tree.num_decision_nodes() == 0)
    fmt::format_to(std::back_inserter(out), "  none: every route is fixed at time 0\n");
  for (int id : tree.decision_nodes()) {
    const BeliefNode& node = tree.node(id);
    if (node.probability < min_probability) {
      ++hidden;
      continue;
    }
    fmt::format_to(std::back_inserter(out), "{}\n", NodeLine(plan, node, node.probability));
    for (int i = 0; i < s.num_robots(); ++i) {
      if (!Contains(node.alive, i)) continue;
      const Eigen::Vector2d from = PositionAt(s, tree, plan.policy, id, i);
      const int finish = tree.FinishDestination(id, i);
      const Eigen::Vector2d to = finish < 0 ? plan.policy.waypoint(node.decision_index, i)
                                            : s.destinations[finish].position;
      fmt::format_to(
          std::back_inserter(out), "    {:<8} {} -> {}{}\n", s.robots[i].name,
          PositionText(s, from), PositionText(s, to),
          finish < 0 ? "" : fmt::format("  finishes at {}", s.destinations[finish].name));
    }
  }
  if (!plan.evaluation.finishes.empty()) {
    fmt::format_to(std::back_inserter(out), "\nFinishes before the last checkpoint:\n");
    for (const Outcome& finish : plan.evaluation.finishes) {
      if (tree.node(finish.node).probability < min_probability) {
        ++hidden;
        continue;
      }
      for (const Route& route : finish.routes) {
        PrintRoute(s, route, fmt::format("  node {:<4} ", finish.node), out);
      }
    }
  }
  fmt::format_to(std::back_inserter(out), "\nOutcomes (routes fixed):\n");
  for (const Outcome& outcome : plan.evaluation.outcomes) {
    if (outcome.probability < min_probability) {
      ++hidden;
      continue;
    }
    const BeliefNode& node = tree.node(outcome.node);
    fmt::format_to(std::back_inserter(out), "{}  ({})\n", NodeLine(plan, node, outcome.probability),
                   ToString(node.kind));
    for (const Route& route : outcome.routes) PrintRoute(s, route, "    ", out);
  }
  if (hidden > 0) {
    fmt::format_to(std::back_inserter(out),
                   "  ({} entries with probability below {:g} not shown)\n", hidden,
                   min_probability);
  }
  PrintCompletionTable(plan, out);
  fmt::format_to(std::back_inserter(out), "\n{}\n", plan.summary.BriefReport());
  return out;
}

void PrintPlan(const Plan& plan, double min_probability) {
  const std::string text = PlanText(plan, min_probability);
  std::fwrite(text.data(), 1, text.size(), stdout);
}

namespace {

// CSV fields are quoted when they hold a separator, a quote or a line break (RFC 4180).
std::string CsvField(std::string_view text) {
  if (text.find_first_of(",\"\r\n") == std::string_view::npos) return std::string(text);
  std::string quoted = "\"";
  for (char c : text) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}

// One row per leg a robot drives (docs/cli.md, "--csv"): from where it is at a node's
// checkpoint to its waypoint (kind waypoint), to the destination it is sent to finish at
// (finish), or, once its route is fixed, to its destination (route).
std::string LegsCsv(const Plan& plan) {
  const Scenario& s = plan.scenario;
  const BeliefTree& tree = plan.tree;
  // Positions in the scenario's frame: latitude and longitude in a geodetic one.
  std::string csv = s.frame.is_geodetic()
                        ? "node,robot,kind,time,lat,lon,probability,from_time,from_lat,from_lon,"
                          "destination,completion_probability,reward\n"
                        : "node,robot,kind,time,x,y,probability,from_time,from_x,from_y,"
                          "destination,completion_probability,reward\n";
  const auto row = [&](int id, int robot, std::string_view kind, double time,
                       const Eigen::Vector2d& planned, const std::string& destination,
                       const Route* route) {
    const BeliefNode& node = tree.node(id);
    const Eigen::Vector2d from = s.frame.FromPlane(PositionAt(s, tree, plan.policy, id, robot));
    const Eigen::Vector2d to = s.frame.FromPlane(planned);
    csv +=
        fmt::format("{},{},{},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{},{},{}\n",
                    id, CsvField(s.robots[robot].name), kind, time, to.x(), to.y(),
                    node.probability, node.time, from.x(), from.y(), CsvField(destination),
                    route ? fmt::format("{:.17g}", route->completion_probability) : "",
                    route ? fmt::format("{:.17g}", route->reward) : "");
  };
  for (int id : tree.decision_nodes()) {
    const BeliefNode& node = tree.node(id);
    const double next = s.CheckpointTime(node.checkpoint + 1);
    for (int i = 0; i < s.num_robots(); ++i) {
      if (Contains(node.alive, i) && tree.FinishDestination(id, i) < 0) {
        row(id, i, "waypoint", next, plan.policy.waypoint(node.decision_index, i), "", nullptr);
      }
    }
  }
  for (const auto& [outcomes, kind] : {std::pair{&plan.evaluation.finishes, "finish"},
                                       std::pair{&plan.evaluation.outcomes, "route"}}) {
    for (const Outcome& outcome : *outcomes) {
      for (const Route& route : outcome.routes) {
        const Destination& d = s.destinations[route.destination];
        row(outcome.node, route.robot, kind, route.arrival, d.position, d.name, &route);
      }
    }
  }
  return csv;
}

struct PlanArguments {
  std::string file;
  std::string method = "auto";
  bool json = false;
  bool dry_run = false;
  bool report = false;
  std::string csv;
  std::string output;
  double min_probability = 0.0;
  Planner::Options options;
};

// `hedge plan --method approximate` decides every decision node of the exact tree up to this
// many (about 10 ms each for pairs); beyond, it writes the root's orders and the all-alive
// branch, so that --max-seconds holds.
constexpr std::int64_t kMaxApproximatePlanDecisionNodes = 2000;

// True if the exact belief tree of `scenario` can be built within `limits` (robot and
// destination sets are bit masks; the size limits).
bool FitsExactTree(const Scenario& scenario, const BeliefTree::Options& limits) {
  return scenario.num_destinations() <= kMaxTreeDestinations &&
         limits.IsValid(scenario.num_robots(), scenario.num_checkpoints(), nullptr);
}

// {"checkpoint", "time", "expected_reward", "method", "orders": {"r1": {"kind": "waypoint",
// "position": [x, y]}, "r3": {"kind": "finish", "destination": "d2"}, ...}}: every robot with
// something to do.
nlohmann::json OrdersJson(const Scenario& scenario, const Orders& orders) {
  nlohmann::json each = nlohmann::json::object();
  for (int r = 0; r < scenario.num_robots(); ++r) {
    const Order& order = orders.orders[r];
    if (order.kind == OrderKind::kIdle) continue;
    nlohmann::json o = {{"kind", ToString(order.kind)}};
    if (order.kind == OrderKind::kWaypoint) {
      // In the scenario's frame ([lat, lon] for a geodetic one), as hedge next writes it.
      const Eigen::Vector2d written = scenario.frame.FromPlane(order.position);
      o["position"] = {written.x(), written.y()};
    } else {
      o["destination"] = scenario.destinations[order.destination].name;
    }
    each[scenario.robots[r].name] = std::move(o);
  }
  return {{"checkpoint", orders.checkpoint},
          {"time", orders.time},
          {"expected_reward", orders.expected_reward},
          {"method", orders.method},
          {"orders", std::move(each)}};
}

std::string OrderText(const Scenario& scenario, const Order& order) {
  switch (order.kind) {
    case OrderKind::kWaypoint:
      return "waypoint " + PositionText(scenario, order.position);
    case OrderKind::kFinish:
      return "finish at " + scenario.destinations[order.destination].name;
    case OrderKind::kDestination:
      return "drive to " + scenario.destinations[order.destination].name;
    case OrderKind::kIdle:
      break;
  }
  return "idle";
}

// A team too large for the exact tree: the root's orders, the all-alive branch and the bound
// (docs/model.md "The approximate method"). Stopped (the limit or Ctrl-C), the branch ends
// where it was: printed as asked, with a line on stderr, status 0 (130 after Ctrl-C).
// The stderr line of a branch that stopped (as ReportStop's for a plan) and the exit status.
int ReportBranchStop(const PlanArguments& args, StopCondition::Reason stopped, double seconds) {
  if (stopped == StopCondition::Reason::kDeadline) {
    fmt::print(stderr,
               "hedge: stopped at the {:g} s limit after {:.2f} s; the orders are the ones "
               "decided so far\n",
               args.options.max_seconds, seconds);
  } else if (stopped == StopCondition::Reason::kCancelled) {
    fmt::print(stderr,
               "hedge: interrupted after {:.2f} s; the orders are the ones decided so far\n",
               seconds);
  }
  return ExitStatus();
}

int RunLargeTeam(const PlanArguments& args, const Scenario& scenario, const StopCondition& stop) {
  if (!args.csv.empty()) {
    throw std::invalid_argument(
        "--csv needs the whole belief tree, which this team is too large for; drop --csv");
  }
  const auto start = std::chrono::steady_clock::now();
  const ApproximatePolicy policy(scenario);
  const std::vector<Orders> branch = AllAliveBranch(policy, stop);
  const double decide_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const StopCondition::Reason stopped = stop.Check();
  const Bound bound = UpperBound(scenario, {}, BoundStop(args.options));
  const double expected = branch.front().expected_reward;
  // How the branch ended, named as a plan's termination is.
  const PlanTermination termination = PlanTerminationOf(stopped, PlanTermination::kConverged);
  std::string text;
  if (args.json) {
    nlohmann::json steps = nlohmann::json::array();
    for (const Orders& orders : branch) steps.push_back(OrdersJson(scenario, orders));
    const nlohmann::json out = {
        {"scenario", scenario.name},
        {"robots", scenario.num_robots()},
        {"destinations", scenario.num_destinations()},
        {"checkpoints", scenario.num_checkpoints()},
        {"expected_reward", expected},
        {"root", OrdersJson(scenario, branch.front())},
        {"all_alive_branch", std::move(steps)},
        {"bound", BoundJson(bound)},
        {"gap", bound.value - expected},
        {"summary",
         {{"method", "approximate"},
          {"termination", ToString(termination)},
          {"message",
           "the team is too large for the exact belief tree: the root's orders "
           "and the all-alive branch, decided one state at a time"},
          {"decide_seconds", decide_seconds},
          {"bound_seconds", bound.seconds}}}};
    text = out.dump(2) + "\n";
  } else {
    auto line = std::back_inserter(text);
    fmt::format_to(
        line,
        "Approximate orders for {}: {} robots, {} destinations, checkpoints {}, time cost {}{}\n",
        scenario.name.empty() ? "(unnamed)" : scenario.name, scenario.num_robots(),
        scenario.num_destinations(), CheckpointList(scenario.checkpoints), scenario.time_cost,
        scenario.robots_may_idle ? ", robots may idle" : "");
    fmt::format_to(line, "Expected reward (estimate: the groups' exact plans): {:.6f}\n", expected);
    fmt::format_to(line, "{}\n", BoundLine(bound, expected));
    for (const Orders& orders : branch) {
      fmt::format_to(line, "\n{} (t = {:g}){}:\n",
                     orders.checkpoint == 0 ? std::string("Root")
                                            : fmt::format("Checkpoint {}", orders.checkpoint),
                     orders.time, orders.checkpoint == 0 ? "" : ", everybody alive");
      for (int r = 0; r < scenario.num_robots(); ++r) {
        if (orders.orders[r].kind == OrderKind::kIdle) continue;
        fmt::format_to(line, "  {:<8} {}\n", scenario.robots[r].name,
                       OrderText(scenario, orders.orders[r]));
      }
    }
    fmt::format_to(line, "\nDecided in {:.3f} s, bound in {:.3f} s ({})\n", decide_seconds,
                   bound.seconds, ToString(termination));
  }
  // As WritePlan: into the file (atomically) when -o names one, else on stdout.
  if (!args.output.empty()) {
    WriteFileAtomically(args.output, text);
    fmt::print("wrote {}\n", args.output);
  } else {
    fmt::print("{}", text);
  }
  FlushStandardOutput();
  return ReportBranchStop(args, stopped, decide_seconds);
}

int WritePlan(const PlanArguments& args, const Plan& plan);

int DryRun(const PlanArguments& args, const Scenario& scenario, const SolveEstimate& estimate) {
  const Planner::Options& options = args.options;
  std::string why;
  const bool fits = options.tree.IsValid(scenario.num_robots(), scenario.num_checkpoints(), &why);
  const double limit = options.max_seconds;
  const bool over = limit > 0 && estimate.seconds > limit;
  if (args.json) {
    nlohmann::json out = {{"scenario", scenario.name},
                          {"robots", scenario.num_robots()},
                          {"checkpoints", scenario.num_checkpoints()},
                          {"nodes", estimate.tree.nodes},
                          {"decision_nodes", estimate.tree.decision_nodes},
                          {"max_decision_nodes", options.tree.max_decision_nodes},
                          {"max_nodes", options.tree.max_nodes},
                          {"within_limit", fits},
                          {"estimated_seconds", estimate.seconds},
                          {"estimate_basis", estimate.basis},
                          {"max_seconds", limit},
                          {"exceeds_max_seconds_by", over ? nlohmann::json(estimate.seconds - limit)
                                                          : nlohmann::json(nullptr)}};
    PrintJson(out);
  } else {
    fmt::print("{}: {}, {}: {}, {} (limit {}){}\n",
               args.file == kStandardInput ? kStandardInputName : args.file,
               Counted(scenario.num_robots(), "robot"),
               Counted(scenario.num_checkpoints(), "checkpoint"),
               Counted(estimate.tree.nodes, "tree node"),
               Counted(estimate.tree.decision_nodes, "decision node"),
               options.tree.max_decision_nodes, fits ? "" : ": too large to plan: " + why);
    std::string against = limit > 0 ? fmt::format(", within --max-seconds {:g}", limit) : "";
    if (over) {
      against = fmt::format(", past --max-seconds {:g} by {}{}", limit,
                            SecondsText(estimate.seconds - limit),
                            estimate.seconds > kFarPastLimit * limit
                                ? ": plan would refuse it"
                                : ": the plan would stop at the limit with the best found so far");
    }
    fmt::print("estimated solve time: {}{} ({})\n", SecondsText(estimate.seconds), against,
               estimate.basis);
  }
  // A report, not a plan: exit 0 whether or not the tree fits (the size, the limit and by how
  // much are on stdout).
  return kExitOk;
}

int RunPlan(const PlanArguments& args) {
  const Scenario scenario = LoadScenarioFile(args.file);
  const Planner::Options& options = args.options;
  const Planner planner(options);
  const SolveEstimate estimate = planner.Estimate(scenario);
  if (args.dry_run) return DryRun(args, scenario, estimate);
  const MethodChoice choice = ChooseMethod(scenario, ParsePlanMethod(args.method), options);
  fmt::print(stderr, "hedge plan: method {}\n", choice.reason);
  if (choice.method == PlanMethod::kApproximate) {
    // The whole tree when it is small enough for a decision at each of its nodes (a few ms
    // each); else the root's orders and the all-alive branch. Ctrl-C cancels either.
    if (!FitsExactTree(scenario, options.tree) ||
        estimate.tree.decision_nodes > kMaxApproximatePlanDecisionNodes) {
      return RunLargeTeam(args, scenario, InterruptStop(options.max_seconds));
    }
    // Stopped (the limit or Ctrl-C), the rest of the tree follows the reactive rule: the best
    // plan so far, written as asked, with the stop line.
    Plan plan = PlanApproximately(scenario, options);
    plan.bound = UpperBound(scenario, {}, BoundStop(options));
    return WritePlan(args, plan);
  }
  Plan plan = PlanExactly(scenario, options);
  plan.bound = UpperBound(scenario, {}, BoundStop(options));
  return WritePlan(args, plan);
}

// docs/model.md's one-to-one rule sends a robot to a destination even at a loss. When the
// whole plan loses in expectation, say so on stderr for each robot and destination whose every
// route loses, with what it costs, and name the option that lets the robot stay idle instead.
// (A plan that gains overall, like the thesis' experiments, stays quiet: its stderr is the
// method line only.)
void WarnAboutForcedLosses(const Plan& plan) {
  const Scenario& s = plan.scenario;
  if (s.robots_may_idle || !(plan.evaluation.expected_reward < 0)) return;
  for (int i = 0; i < s.num_robots(); ++i) {
    for (int d = 0; d < s.num_destinations(); ++d) {
      bool routed = false, every_loss = true;
      double best = -std::numeric_limits<double>::infinity(), expected = 0.0;
      for (const auto* outcomes : {&plan.evaluation.outcomes, &plan.evaluation.finishes}) {
        for (const Outcome& outcome : *outcomes) {
          for (const Route& route : outcome.routes) {
            if (route.robot != i || route.destination != d) continue;
            routed = true;
            every_loss = every_loss && route.reward < 0;
            best = std::max(best, route.reward);
            expected += route.completion_probability * route.reward;
          }
        }
      }
      if (!routed || !every_loss) continue;
      fmt::print(stderr,
                 "hedge plan: warning: {} is sent to {} at a loss in every branch that sends it "
                 "there (reward at best {:g}, {:g} of the expected reward); with robots_may_idle: "
                 "true in the scenario it may stay idle and earn 0 instead\n",
                 s.robots[i].name, s.destinations[d].name, best, expected);
    }
  }
}

int WritePlan(const PlanArguments& args, const Plan& plan) {
  // The CSV first: if it cannot be written, nothing has been printed as if all went well.
  if (!args.csv.empty()) WriteFileAtomically(args.csv, LegsCsv(plan));
  if (!args.output.empty()) {
    if (args.json) {
      // Straight to the file: a 10^5-node plan is tens of megabytes of JSON.
      WriteFileAtomically(args.output, [&](std::ostream& out) { WriteJson(plan, out); });
    } else {
      std::string text = PlanText(plan, args.min_probability);
      if (args.report) text += "\n" + plan.summary.FullReport();
      WriteFileAtomically(args.output, text);
    }
    fmt::print("wrote {}\n", args.output);
    FlushStandardOutput();
  } else if (args.json) {
    WriteJson(plan, std::cout);
    FlushStandardOutput();
  } else {
    PrintPlan(plan, args.min_probability);
    if (args.report) fmt::print("\n{}", plan.summary.FullReport());
    FlushStandardOutput();
  }
  ReportStop(plan);  // after the plan, so that a long plan does not scroll it away
  WarnAboutForcedLosses(plan);
  const bool interrupted = Interrupted() || plan.summary.termination == PlanTermination::kCancelled;
  return interrupted ? kExitInterrupted : kExitOk;
}

}  // namespace

Command AddPlanCommand(CLI::App& app) {
  auto args = std::make_shared<PlanArguments>();
  CLI::App* plan = app.add_subcommand("plan", "plan a scenario and print the plan");
  plan->add_option("file", args->file, "scenario YAML file (- reads standard input)")->required();
  plan->add_flag("--json", args->json, "print the plan as JSON on stdout (reusable: --plan)");
  plan->add_option("-o,--output", args->output,
                   "write the plan (text, or JSON with --json) to this file instead of stdout, "
                   "atomically");
  plan->add_option("--csv", args->csv,
                   "also write every leg (waypoints, finishes, routes) to this CSV file");
  plan->add_option("--min-probability", args->min_probability,
                   "do not list nodes and outcomes less likely than this")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  plan->add_flag("--dry-run", args->dry_run,
                 "print the belief tree's size and the estimated solve time without planning");
  plan->add_option("--method", args->method,
                   "exact, approximate (groups planned exactly, one state at a time) or auto "
                   "(exact when the tree and the time estimate fit)")
      ->capture_default_str()
      ->check(CLI::IsMember({"exact", "approximate", "auto"}));
  plan->add_flag("--report", args->report, "append the planner's full report");
  plan->add_option("--max-nodes", args->options.tree.max_nodes,
                   "refuse trees with more nodes in all (leaves included) than this")
      ->capture_default_str()
      ->transform(WholeNumber())
      ->check(CLI::PositiveNumber);
  plan->add_option("--max-decision-nodes", args->options.tree.max_decision_nodes,
                   "refuse trees with more decision nodes than this")
      ->capture_default_str()
      ->transform(WholeNumber())
      ->check(CLI::PositiveNumber);
  AddPlanningOptions(plan, args->options,
                     "stop searching after this many seconds and print the best plan found, with "
                     "a line on stderr (exit 0; 0: no limit); refuse trees estimated far past it");
  return [plan, args]() -> int {
    if (!*plan) return -1;
    return Guarded(args->file, [&] { return RunPlan(*args); });
  };
}

}  // namespace hedge::cli

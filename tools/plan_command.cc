// hedge plan: plan a scenario and print the plan (text or JSON).
#include <iostream>
#include <string>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "cli_common.h"
#include "hedge/evaluate.h"
#include "hedge/json.h"
#include "hedge/planner.h"
#include "plan_text.h"

namespace hedge::cli {

void PrintPlan(const Plan& plan) {
  const Scenario& s = plan.scenario;
  const BeliefTree& tree = plan.tree;
  fmt::print("Plan for {}: {} robots, {} destinations, checkpoints [{}], time cost {}\n",
             s.name.empty() ? "(unnamed)" : s.name, s.num_robots(), s.num_destinations(),
             fmt::join(s.checkpoints, ", "), s.time_cost);
  fmt::print("Expected reward: {:.6f}\n\n", plan.evaluation.expected_reward);
  fmt::print("Decision nodes (where each alive robot is at the next checkpoint):\n");
  if (tree.num_decision_nodes() == 0) fmt::print("  none: every route is fixed at time 0\n");
  for (int id : tree.decision_nodes()) {
    const BeliefNode& node = tree.node(id);
    fmt::print("  node {:<4} t = {:<6g} probability {:.6f}  alive: {}  dead: {}\n", id, node.time,
               node.probability, RobotNames(s, node.alive), RobotNames(s, node.dead));
    for (int i = 0; i < s.num_robots(); ++i) {
      if (!Contains(node.alive, i)) continue;
      const Eigen::Vector2d from = PositionAt(s, tree, plan.policy, id, i);
      const Eigen::Vector2d to = plan.policy.waypoint(node.decision_index, i);
      const int finish = tree.FinishDestination(id, i);
      fmt::print("    {:<8} ({:9.4f}, {:9.4f}) -> ({:9.4f}, {:9.4f}){}\n", s.robots[i].name, from.x(),
                 from.y(), to.x(), to.y(),
                 finish < 0 ? "" : fmt::format("  finishes at {}", s.destinations[finish].name));
    }
  }
  if (!plan.evaluation.finishes.empty()) {
    fmt::print("\nFinishes before the last checkpoint:\n");
    for (const Outcome& finish : plan.evaluation.finishes) {
      for (const Route& route : finish.routes) {
        fmt::print("  node {:<4} {:<8} -> {:<8} arrives {:8.4f}  completes with probability "
                   "{:6.2f}%  reward {:8.4f}\n",
                   finish.node, s.robots[route.robot].name, s.destinations[route.destination].name,
                   route.arrival, 100.0 * route.completion_probability, route.reward);
      }
    }
  }
  fmt::print("\nOutcomes (routes fixed):\n");
  for (const Outcome& outcome : plan.evaluation.outcomes) {
    const BeliefNode& node = tree.node(outcome.node);
    fmt::print("  node {:<4} t = {:<6g} probability {:.6f}  alive: {}  dead: {}  ({})\n", node.id,
               node.time, outcome.probability, RobotNames(s, node.alive), RobotNames(s, node.dead),
               ToString(node.kind));
    for (const Route& route : outcome.routes) {
      fmt::print("    {:<8} -> {:<8} arrives {:8.4f}  completes with probability {:6.2f}%  "
                 "reward {:8.4f}\n",
                 s.robots[route.robot].name, s.destinations[route.destination].name,
                 route.arrival, 100.0 * route.completion_probability, route.reward);
    }
  }
  fmt::print("\n{}\n", plan.summary.BriefReport());
}

namespace {

int RunPlan(const std::string& file, bool json, bool dry_run, bool report,
            const Planner::Options& options) {
  const Scenario scenario = LoadScenarioFile(file);
  if (dry_run) {
    const TreeSize size =
        EstimateTreeSize(scenario.num_robots(), scenario.num_checkpoints());
    const std::string why = options.tree.WhyTooLarge(scenario.num_robots(), scenario.num_checkpoints());
    const bool fits = why.empty();
    if (json) {
      nlohmann::json out = {{"scenario", scenario.name},
                            {"robots", scenario.num_robots()},
                            {"checkpoints", scenario.num_checkpoints()},
                            {"nodes", size.nodes},
                            {"decision_nodes", size.decision_nodes},
                            {"max_decision_nodes", options.tree.max_decision_nodes},
                            {"max_nodes", options.tree.max_nodes},
                            {"within_limit", fits}};
      PrintJson(out);
    } else {
      fmt::print("{}: {} robots, {} checkpoints: {} tree nodes, {} decision nodes (limit {}){}\n",
                 file, scenario.num_robots(), scenario.num_checkpoints(), size.nodes,
                 size.decision_nodes, options.tree.max_decision_nodes,
                 fits ? "" : ": too large to plan: " + why);
    }
    return fits ? kExitOk : kExitInvalidScenario;
  }
  const Planner planner(options);
  const Plan plan = planner.Solve(scenario);
  if (json) {
    WriteJson(plan, std::cout);
    FlushStandardOutput();
  } else {
    PrintPlan(plan);
    if (report) fmt::print("\n{}", plan.summary.FullReport());
  }
  return kExitOk;
}

struct PlanArguments {
  std::string file;
  bool json = false;
  bool dry_run = false;
  bool report = false;
  Planner::Options options;
};

}  // namespace

Command AddPlanCommand(CLI::App& app) {
  auto args = std::make_shared<PlanArguments>();
  CLI::App* plan = app.add_subcommand("plan", "plan a scenario and print the plan");
  plan->add_option("file", args->file, "scenario YAML file")->required();
  plan->add_flag("--json", args->json, "print the plan as JSON on stdout");
  plan->add_flag("--dry-run", args->dry_run, "print the belief tree's size without planning");
  plan->add_flag("--report", args->report, "append the planner's full report");
  plan->add_option("--max-nodes", args->options.tree.max_nodes,
                   "refuse trees with more nodes in all (leaves included) than this")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  plan->add_option("--max-decision-nodes", args->options.tree.max_decision_nodes,
                   "refuse trees with more decision nodes than this")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  plan->add_option("--max-seconds", args->options.max_solve_seconds,
                   "stop searching after this many seconds and print the best plan found")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  plan->add_option("--max-starts", args->options.max_starts, "starting assignments to try")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  return [plan, args]() -> int {
    if (!*plan) return -1;
    return Guarded(args->file, [&] {
      return RunPlan(args->file, args->json, args->dry_run, args->report, args->options);
    });
  };
}

}  // namespace hedge::cli

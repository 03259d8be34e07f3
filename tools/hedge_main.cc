// The hedge command line: parses arguments, calls the library, prints. No model logic here.
#include <cstdio>
#include <exception>
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "hedge/belief_tree.h"
#include "hedge/evaluate.h"
#include "hedge/json.h"
#include "hedge/planner.h"
#include "hedge/scenario.h"

namespace {

// Exit statuses (README "CLI").
constexpr int kExitOk = 0;
constexpr int kExitInvalidScenario = 1;
constexpr int kExitUsage = 2;

std::string Names(const hedge::Scenario& scenario, hedge::RobotSet set) {
  std::string names;
  for (int i = 0; i < scenario.num_robots(); ++i) {
    if (!hedge::Contains(set, i)) continue;
    if (!names.empty()) names += ' ';
    names += scenario.robots[i].name;
  }
  return names.empty() ? "-" : names;
}

void PrintPlan(const hedge::Plan& plan) {
  const hedge::Scenario& s = plan.scenario;
  const hedge::BeliefTree& tree = plan.tree;
  fmt::print("Plan for {}: {} robots, {} destinations, checkpoints [{}], time cost {}\n",
             s.name.empty() ? "(unnamed)" : s.name, s.num_robots(), s.num_destinations(),
             fmt::join(s.checkpoints, ", "), s.time_cost);
  fmt::print("Expected reward: {:.6f}\n\n", plan.evaluation.expected_reward);
  fmt::print("Decision nodes (where each alive robot is at the next checkpoint):\n");
  if (tree.num_decision_nodes() == 0) fmt::print("  none: every route is fixed at time 0\n");
  for (int id : tree.decision_nodes()) {
    const hedge::BeliefNode& node = tree.node(id);
    fmt::print("  node {:<4} t = {:<6g} probability {:.6f}  alive: {}  dead: {}\n", id, node.time,
               node.probability, Names(s, node.alive), Names(s, node.dead));
    for (int i = 0; i < s.num_robots(); ++i) {
      if (!hedge::Contains(node.alive, i)) continue;
      const Eigen::Vector2d from = hedge::PositionAt(s, tree, plan.policy, id, i);
      const Eigen::Vector2d to = plan.policy.waypoint(node.decision_index, i);
      const int finish = tree.FinishDestination(id, i);
      fmt::print("    {:<8} ({:9.4f}, {:9.4f}) -> ({:9.4f}, {:9.4f}){}\n", s.robots[i].name, from.x(),
                 from.y(), to.x(), to.y(),
                 finish < 0 ? "" : fmt::format("  finishes at {}", s.destinations[finish].name));
    }
  }
  if (!plan.evaluation.finishes.empty()) {
    fmt::print("\nFinishes before the last checkpoint:\n");
    for (const hedge::Outcome& finish : plan.evaluation.finishes) {
      for (const hedge::Route& route : finish.routes) {
        fmt::print("  node {:<4} {:<8} -> {:<8} arrives {:8.4f}  completes with probability "
                   "{:6.2f}%  reward {:8.4f}\n",
                   finish.node, s.robots[route.robot].name, s.destinations[route.destination].name,
                   route.arrival, 100.0 * route.completion_probability, route.reward);
      }
    }
  }
  fmt::print("\nOutcomes (routes fixed):\n");
  for (const hedge::Outcome& outcome : plan.evaluation.outcomes) {
    const hedge::BeliefNode& node = tree.node(outcome.node);
    fmt::print("  node {:<4} t = {:<6g} probability {:.6f}  alive: {}  dead: {}  ({})\n", node.id,
               node.time, outcome.probability, Names(s, node.alive), Names(s, node.dead),
               hedge::ToString(node.kind));
    for (const hedge::Route& route : outcome.routes) {
      fmt::print("    {:<8} -> {:<8} arrives {:8.4f}  completes with probability {:6.2f}%  "
                 "reward {:8.4f}\n",
                 s.robots[route.robot].name, s.destinations[route.destination].name,
                 route.arrival, 100.0 * route.completion_probability, route.reward);
    }
  }
  fmt::print("\n{}\n", plan.summary.BriefReport());
}

int RunPlan(const std::string& file, bool json, bool dry_run, bool report,
            const hedge::Planner::Options& options) {
  const hedge::Scenario scenario = hedge::LoadScenarioFile(file);
  if (dry_run) {
    const hedge::TreeSize size =
        hedge::EstimateTreeSize(scenario.num_robots(), scenario.num_checkpoints());
    const bool fits = size.decision_nodes <= options.tree.max_decision_nodes;
    if (json) {
      nlohmann::json out = {{"scenario", scenario.name},
                            {"robots", scenario.num_robots()},
                            {"checkpoints", scenario.num_checkpoints()},
                            {"nodes", size.nodes},
                            {"decision_nodes", size.decision_nodes},
                            {"max_decision_nodes", options.tree.max_decision_nodes},
                            {"within_limit", fits}};
      fmt::print("{}\n", out.dump(2));
    } else {
      fmt::print("{}: {} robots, {} checkpoints: {} tree nodes, {} decision nodes (limit {}){}\n",
                 file, scenario.num_robots(), scenario.num_checkpoints(), size.nodes,
                 size.decision_nodes, options.tree.max_decision_nodes,
                 fits ? "" : ": too large to plan");
    }
    return fits ? kExitOk : kExitInvalidScenario;
  }
  const hedge::Planner planner(options);
  const hedge::Plan plan = planner.Solve(scenario);
  if (json) {
    fmt::print("{}\n", hedge::ToJson(plan).dump(2));
  } else {
    PrintPlan(plan);
    if (report) fmt::print("\n{}", plan.summary.FullReport());
  }
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"hedge: plans proactive hedging paths for robot teams that may fail and talk only "
               "at checkpoints"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "hedge 0.1.0");

  hedge::Planner::Options options;
  std::string file;
  bool json = false;
  bool dry_run = false;
  bool report = false;
  CLI::App* plan = app.add_subcommand("plan", "plan a scenario and print the plan");
  plan->add_option("file", file, "scenario YAML file")->required();
  plan->add_flag("--json", json, "print the plan as JSON on stdout");
  plan->add_flag("--dry-run", dry_run, "print the belief tree's size without planning");
  plan->add_flag("--report", report, "append the planner's full report");
  plan->add_option("--max-decision-nodes", options.tree.max_decision_nodes,
                   "refuse trees with more decision nodes than this")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  plan->add_option("--max-starts", options.max_starts, "starting assignments to try")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitUsage;
  }

  try {
    if (*plan) return RunPlan(file, json, dry_run, report, options);
  } catch (const hedge::ScenarioError& e) {
    for (const std::string& problem : e.problems()) fmt::print(stderr, "error: {}\n", problem);
    return kExitInvalidScenario;
  } catch (const std::length_error& e) {
    fmt::print(stderr, "error: {}: {}\n", file, e.what());
    return kExitInvalidScenario;
  } catch (const std::exception& e) {
    fmt::print(stderr, "error: {}: {}\n", file, e.what());
    return kExitInvalidScenario;
  }
  return kExitUsage;
}

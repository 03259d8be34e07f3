#include "hedge/json.h"

namespace hedge {
namespace {

nlohmann::json Point(const Eigen::Vector2d& p) { return nlohmann::json::array({p.x(), p.y()}); }

nlohmann::json Names(const Scenario& scenario, RobotSet set) {
  nlohmann::json names = nlohmann::json::array();
  for (int i = 0; i < scenario.num_robots(); ++i) {
    if (Contains(set, i)) names.push_back(scenario.robots[i].name);
  }
  return names;
}

}  // namespace

nlohmann::json ToJson(const Plan& plan) {
  const Scenario& scenario = plan.scenario;
  const BeliefTree& tree = plan.tree;
  nlohmann::json out;
  out["scenario"] = scenario.name;
  out["expected_reward"] = plan.evaluation.expected_reward;
  out["nodes"] = nlohmann::json::array();
  for (const BeliefNode& node : tree.nodes()) {
    nlohmann::json j;
    j["id"] = node.id;
    j["parent"] = node.parent < 0 ? nlohmann::json(nullptr) : nlohmann::json(node.parent);
    j["checkpoint"] = node.checkpoint;
    j["time"] = node.time;
    j["probability"] = node.probability;
    j["kind"] = ToString(node.kind);
    j["alive"] = Names(scenario, node.alive);
    j["dead"] = Names(scenario, node.dead);
    j["finished"] = Names(scenario, node.finished);
    j["positions"] = nlohmann::json::object();
    for (int i = 0; i < scenario.num_robots(); ++i) {
      if (Contains(node.alive, i)) {
        j["positions"][scenario.robots[i].name] = Point(PositionAt(scenario, tree, plan.policy, node.id, i));
      }
    }
    if (node.kind == NodeKind::kDecision) {
      j["waypoints"] = nlohmann::json::object();
      for (int i = 0; i < scenario.num_robots(); ++i) {
        if (Contains(node.alive, i)) {
          j["waypoints"][scenario.robots[i].name] = Point(plan.policy.waypoint(node.decision_index, i));
        }
      }
    }
    out["nodes"].push_back(std::move(j));
  }
  out["outcomes"] = nlohmann::json::array();
  for (const Outcome& outcome : plan.evaluation.outcomes) {
    nlohmann::json j;
    j["node"] = outcome.node;
    j["probability"] = outcome.probability;
    j["contribution"] = outcome.contribution;
    j["routes"] = nlohmann::json::array();
    for (const Route& route : outcome.routes) {
      j["routes"].push_back({{"robot", scenario.robots[route.robot].name},
                             {"destination", scenario.destinations[route.destination].name},
                             {"arrival", route.arrival},
                             {"completion_probability", route.completion_probability},
                             {"reward", route.reward}});
    }
    out["outcomes"].push_back(std::move(j));
  }
  const Planner::Summary& s = plan.summary;
  out["summary"] = {{"termination", ToString(s.termination)},
                    {"message", s.message},
                    {"iterations", s.iterations},
                    {"decision_nodes", s.num_decision_nodes},
                    {"waypoints", s.num_waypoints},
                    {"starts", s.num_starts},
                    {"alternations", s.num_alternations},
                    {"continuous_solves", s.num_continuous_solves},
                    {"tree_seconds", s.tree_seconds},
                    {"solve_seconds", s.solve_seconds},
                    {"total_seconds", s.total_seconds}};
  return out;
}

}  // namespace hedge

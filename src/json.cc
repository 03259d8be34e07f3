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

nlohmann::json OutcomesJson(const Scenario& scenario, const std::vector<Outcome>& outcomes) {
  nlohmann::json out = nlohmann::json::array();
  for (const Outcome& outcome : outcomes) {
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
    out.push_back(std::move(j));
  }
  return out;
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
      j["finishing"] = nlohmann::json::object();
      for (int i = 0; i < scenario.num_robots(); ++i) {
        if (!Contains(node.alive, i)) continue;
        j["waypoints"][scenario.robots[i].name] = Point(plan.policy.waypoint(node.decision_index, i));
        if (const int d = tree.FinishDestination(node.id, i); d >= 0) {
          j["finishing"][scenario.robots[i].name] = scenario.destinations[d].name;
        }
      }
    }
    j["closed"] = nlohmann::json::array();
    for (int d = 0; d < scenario.num_destinations(); ++d) {
      if (Contains(node.closed, d)) j["closed"].push_back(scenario.destinations[d].name);
    }
    out["nodes"].push_back(std::move(j));
  }
  out["outcomes"] = OutcomesJson(scenario, plan.evaluation.outcomes);
  out["finishes"] = OutcomesJson(scenario, plan.evaluation.finishes);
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

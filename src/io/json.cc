// JSON output of plans (docs/file-formats.md, "JSON output"); the reader is src/io/plan_reader.cc.
#include "hedge/io/json.h"

#include <cmath>
#include <string>
#include <vector>

#include "model/scenario_fields.h"
#include "model/scenario_rules.h"

namespace hedge {
namespace {

nlohmann::json Point(const Eigen::Vector2d& p) { return nlohmann::json::array({p.x(), p.y()}); }

// The scenario in the scenario file's schema (docs/file-formats.md, "Scenario files"), failure
// rates rather than survival, every number at full precision: what ReadPlanJson re-plans nothing
// from. Its fields are those of src/model/scenario_fields.h (nlohmann::json sorts the keys).
template <typename T>
nlohmann::json RecordJson(const T& record);
nlohmann::json ValueJson(const std::string& value) { return value; }
nlohmann::json ValueJson(double value) { return value; }
nlohmann::json ValueJson(bool value) { return value; }
// A number for a constant rate (as plan files always had), else the file's list of pieces.
nlohmann::json ValueJson(const FailureRate& value) {
  if (value.IsConstant() && !std::isfinite(value.pieces[0].until)) return value.pieces[0].rate;
  nlohmann::json pieces = nlohmann::json::array();
  for (const RatePiece& piece : value.pieces) {
    nlohmann::json p = {{"rate", piece.rate}};
    if (std::isfinite(piece.until)) p["until"] = piece.until;
    pieces.push_back(std::move(p));
  }
  return pieces;
}
nlohmann::json ValueJson(const Eigen::Vector2d& value) { return Point(value); }
nlohmann::json ValueJson(const std::vector<double>& value) { return value; }
nlohmann::json ValueJson(FrameType value) { return ToString(value); }
nlohmann::json ValueJson(const Frame& value) { return RecordJson(value); }
template <typename T>
nlohmann::json ValueJson(const std::vector<T>& records) {
  nlohmann::json array = nlohmann::json::array();
  for (const T& record : records) array.push_back(RecordJson(record));
  return array;
}
template <typename T>
nlohmann::json RecordJson(const T& record) {
  nlohmann::json object = nlohmann::json::object();
  internal::Fields<T>::Visit([&](const internal::FieldInfo& field, auto member) {
    object[std::string(field.key)] = ValueJson(record.*member);
  });
  return object;
}
// Positions as the scenario file writes them (its frame).
nlohmann::json InputJson(const Scenario& scenario) {
  return RecordJson(internal::WrittenInFrame(scenario));
}

nlohmann::json Names(const Scenario& scenario, RobotSet set) {
  nlohmann::json names = nlohmann::json::array();
  for (int i = 0; i < scenario.num_robots(); ++i) {
    if (Contains(set, i)) names.push_back(scenario.robots[i].name);
  }
  return names;
}

nlohmann::json OutcomeJson(const Scenario& scenario, const Outcome& outcome) {
  nlohmann::json routes = nlohmann::json::array();
  for (const Route& route : outcome.routes) {
    routes.push_back({{"robot", scenario.robots[route.robot].name},
                      {"destination", scenario.destinations[route.destination].name},
                      {"arrival", route.arrival},
                      {"completion_probability", route.completion_probability},
                      {"reward", route.reward}});
  }
  return {{"node", outcome.node},
          {"probability", outcome.probability},
          {"contribution", outcome.contribution},
          {"routes", std::move(routes)}};
}

nlohmann::json NodeJson(const Plan& plan, const BeliefNode& node) {
  const Scenario& scenario = plan.scenario;
  const BeliefTree& tree = plan.tree;
  nlohmann::json j;
  j["id"] = node.id;
  j["parent"] = node.parent < 0 ? nlohmann::json(nullptr) : nlohmann::json(node.parent);
  j["checkpoint"] = node.checkpoint;
  j["time"] = node.time;
  j["probability"] = node.probability;
  j["kind"] = ToString(node.kind);
  j["alive"] = Names(scenario, node.alive);
  j["dead"] = Names(scenario, node.dead);
  nlohmann::json finished = nlohmann::json::object();
  for (int i = 0; i < scenario.num_robots(); ++i) {
    if (!Contains(node.finished, i)) continue;
    const int d = tree.FinishedDestination(node.id, i);
    finished[scenario.robots[i].name] =
        d >= 0 ? nlohmann::json(scenario.destinations[d].name) : nlohmann::json(nullptr);
  }
  j["finished"] = std::move(finished);
  nlohmann::json positions = nlohmann::json::object();
  for (int i = 0; i < scenario.num_robots(); ++i) {
    if (Contains(node.alive, i)) {
      positions[scenario.robots[i].name] =
          Point(scenario.frame.FromPlane(PositionAt(scenario, tree, plan.policy, node.id, i)));
    }
  }
  j["positions"] = std::move(positions);
  if (node.kind == NodeKind::kDecision) {
    nlohmann::json waypoints = nlohmann::json::object();
    nlohmann::json finishing = nlohmann::json::object();
    for (int i = 0; i < scenario.num_robots(); ++i) {
      if (!Contains(node.alive, i)) continue;
      // A finisher's waypoint is its destination's position: where it is at the next checkpoint.
      const int d = tree.FinishDestination(node.id, i);
      waypoints[scenario.robots[i].name] =
          Point(scenario.frame.FromPlane(d >= 0 ? scenario.destinations[d].position
                                                : plan.policy.waypoint(node.decision_index, i)));
      if (d >= 0) finishing[scenario.robots[i].name] = scenario.destinations[d].name;
    }
    j["waypoints"] = std::move(waypoints);
    j["finishing"] = std::move(finishing);
  }
  nlohmann::json closed = nlohmann::json::array();
  for (int d = 0; d < scenario.num_destinations(); ++d) {
    if (Contains(node.closed, d)) closed.push_back(scenario.destinations[d].name);
  }
  j["closed"] = std::move(closed);
  return j;
}

}  // namespace

nlohmann::json BoundJson(const Bound& bound) {
  return {{"value", bound.value},
          {"method", bound.method},
          {"confidence", bound.confidence ? nlohmann::json(*bound.confidence) : nlohmann::json()},
          {"standard_error", bound.standard_error},
          {"samples", bound.num_samples},
          {"patterns", bound.num_patterns},
          {"no_failure_value", bound.no_failure_value}};
}

namespace {

nlohmann::json SummaryJson(const Planner::Summary& s) {
  return {{"termination", ToString(s.termination)},
          {"message", s.message},
          {"method", s.method},
          {"iterations", s.iterations},
          {"decision_nodes", s.num_decision_nodes},
          {"waypoints", s.num_waypoints},
          {"starts", s.num_starts},
          {"alternations", s.num_alternations},
          {"continuous_solves", s.num_continuous_solves},
          {"tree_seconds", s.tree_seconds},
          {"solve_seconds", s.solve_seconds},
          {"total_seconds", s.total_seconds}};
}

// The top-level members in the order nlohmann::json (a sorted map) prints them, so that
// ToJson(plan).dump() and WriteJson hold the same text apart from whitespace.
template <typename Member>
void ForEachMember(const Plan& plan, Member&& member) {
  const Scenario& scenario = plan.scenario;
  if (plan.bound) {
    member(
        "bound", [&](auto&& element) { element(BoundJson(*plan.bound)); }, false);
  }
  member(
      "expected_reward",
      [&](auto&& element) { element(nlohmann::json(plan.evaluation.expected_reward)); }, false);
  member(
      "finishes",
      [&](auto&& element) {
        for (const Outcome& outcome : plan.evaluation.finishes)
          element(OutcomeJson(scenario, outcome));
      },
      true);
  member(
      "input", [&](auto&& element) { element(InputJson(scenario)); }, false);
  member(
      "nodes",
      [&](auto&& element) {
        for (const BeliefNode& node : plan.tree.nodes()) element(NodeJson(plan, node));
      },
      true);
  member(
      "outcomes",
      [&](auto&& element) {
        for (const Outcome& outcome : plan.evaluation.outcomes)
          element(OutcomeJson(scenario, outcome));
      },
      true);
  member(
      "scenario", [&](auto&& element) { element(nlohmann::json(scenario.name)); }, false);
  member(
      "summary", [&](auto&& element) { element(SummaryJson(plan.summary)); }, false);
}

}  // namespace

nlohmann::json ToJson(const Plan& plan) {
  nlohmann::json out = nlohmann::json::object();
  ForEachMember(plan, [&](const char* key, auto&& elements, bool is_array) {
    nlohmann::json& value = out[key];
    if (is_array) value = nlohmann::json::array();
    elements([&](nlohmann::json element) {
      if (is_array) {
        value.push_back(std::move(element));
      } else {
        value = std::move(element);
      }
    });
  });
  return out;
}

void WriteJson(const Plan& plan, std::ostream& out) {
  // One member, or one array element, at a time: the whole document of a large plan would
  // take megabytes of small allocations before the first byte is written.
  out << "{";
  const char* separator = "\n";
  ForEachMember(plan, [&](const char* key, auto&& elements, bool is_array) {
    out << separator << "  \"" << key << "\": ";
    separator = ",\n";
    if (!is_array) {
      elements([&](const nlohmann::json& value) { out << value.dump(); });
      return;
    }
    out << "[";
    const char* item = "\n    ";
    bool any = false;
    elements([&](const nlohmann::json& element) {
      out << item << element.dump();
      item = ",\n    ";
      any = true;
    });
    out << (any ? "\n  ]" : "]");
  });
  out << "\n}\n";
}

}  // namespace hedge

// JSON output of plans (docs/file-formats.md, "JSON output"); the reader is src/io/plan_reader.cc.
#include "hedge/io/json.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <string_view>
#include <type_traits>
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
// ToJson(plan).dump() and WriteJson hold the same text apart from whitespace. The arrays' elements
// are handed over as the plan's nodes and outcomes, the other members as JSON values.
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
        for (const Outcome& outcome : plan.evaluation.finishes) element(outcome);
      },
      true);
  member(
      "input", [&](auto&& element) { element(InputJson(scenario)); }, false);
  member(
      "nodes",
      [&](auto&& element) {
        for (const BeliefNode& node : plan.tree.nodes()) element(node);
      },
      true);
  member(
      "outcomes",
      [&](auto&& element) {
        for (const Outcome& outcome : plan.evaluation.outcomes) element(outcome);
      },
      true);
  member(
      "scenario", [&](auto&& element) { element(nlohmann::json(scenario.name)); }, false);
  member(
      "summary", [&](auto&& element) { element(SummaryJson(plan.summary)); }, false);
}

nlohmann::json ElementJson(const Plan& plan, const BeliefNode& node) {
  return NodeJson(plan, node);
}
nlohmann::json ElementJson(const Plan& plan, const Outcome& outcome) {
  return OutcomeJson(plan.scenario, outcome);
}
nlohmann::json ElementJson(const Plan&, const nlohmann::json& value) { return value; }

}  // namespace

nlohmann::json ToJson(const Plan& plan) {
  nlohmann::json out = nlohmann::json::object();
  ForEachMember(plan, [&](const char* key, auto&& elements, bool is_array) {
    nlohmann::json& value = out[key];
    if (is_array) value = nlohmann::json::array();
    elements([&](const auto& element) {
      if (is_array) {
        value.push_back(ElementJson(plan, element));
      } else {
        value = ElementJson(plan, element);
      }
    });
  });
  return out;
}

namespace {

// The text nlohmann::json's dump() gives a node's and an outcome's object (NodeJson, OutcomeJson),
// written without building them: for a tree of 10^5 nodes the objects' small allocations were
// most of `hedge plan --json`'s time after the plan (issue 20: the whole command within the
// limit plus a second). Keys in nlohmann's order (sorted, and robot names sorted as its map
// sorts them); json_test checks that every element's text is ToJson's dump() byte for byte.
class ElementWriter {
 public:
  explicit ElementWriter(const Plan& plan) : plan_(plan) {
    const Scenario& scenario = plan.scenario;
    // Names as dump() quotes and escapes them (and rejects them: invalid UTF-8 throws here).
    for (const Robot& robot : scenario.robots) robots_.push_back(nlohmann::json(robot.name).dump());
    for (const Destination& d : scenario.destinations)
      destinations_.push_back(nlohmann::json(d.name).dump());
    by_name_.resize(robots_.size());
    std::iota(by_name_.begin(), by_name_.end(), 0);
    std::stable_sort(by_name_.begin(), by_name_.end(), [&](int a, int b) {
      return scenario.robots[a].name < scenario.robots[b].name;
    });
  }

  void Node(const BeliefNode& node, std::string* out) const {
    const Scenario& scenario = plan_.scenario;
    const BeliefTree& tree = plan_.tree;
    const int n = scenario.num_robots();
    out->append("{\"alive\":");
    Names(node.alive, out);
    out->append(",\"checkpoint\":");
    Integer(node.checkpoint, out);
    out->append(",\"closed\":[");
    const char* comma = "";
    for (int d = 0; d < scenario.num_destinations(); ++d) {
      if (!Contains(node.closed, d)) continue;
      out->append(comma).append(destinations_[d]);
      comma = ",";
    }
    out->append("],\"dead\":");
    Names(node.dead, out);
    out->append(",\"finished\":");
    ObjectOf(node.finished, out, [&](int i) {
      const int d = tree.FinishedDestination(node.id, i);
      out->append(d >= 0 ? std::string_view(destinations_[d]) : std::string_view("null"));
    });
    const bool decision = node.kind == NodeKind::kDecision;
    if (decision) {
      RobotSet finishing = 0;
      for (int i = 0; i < n; ++i) {
        if (Contains(node.alive, i) && tree.FinishDestination(node.id, i) >= 0)
          finishing |= RobotSet{1} << i;
      }
      out->append(",\"finishing\":");
      ObjectOf(finishing, out,
               [&](int i) { out->append(destinations_[tree.FinishDestination(node.id, i)]); });
    }
    out->append(",\"id\":");
    Integer(node.id, out);
    out->append(",\"kind\":").append(nlohmann::json(ToString(node.kind)).dump());
    out->append(",\"parent\":");
    if (node.parent < 0) {
      out->append("null");
    } else {
      Integer(node.parent, out);
    }
    out->append(",\"positions\":");
    ObjectOf(node.alive, out, [&](int i) {
      Point(scenario.frame.FromPlane(PositionAt(scenario, tree, plan_.policy, node.id, i)), out);
    });
    out->append(",\"probability\":");
    Number(node.probability, out);
    out->append(",\"time\":");
    Number(node.time, out);
    if (decision) {
      out->append(",\"waypoints\":");
      ObjectOf(node.alive, out, [&](int i) {
        // A finisher's waypoint is its destination's position, as in NodeJson.
        const int d = tree.FinishDestination(node.id, i);
        Point(scenario.frame.FromPlane(d >= 0 ? scenario.destinations[d].position
                                              : plan_.policy.waypoint(node.decision_index, i)),
              out);
      });
    }
    out->push_back('}');
  }

  void Outcome(const hedge::Outcome& outcome, std::string* out) const {
    out->append("{\"contribution\":");
    Number(outcome.contribution, out);
    out->append(",\"node\":");
    Integer(outcome.node, out);
    out->append(",\"probability\":");
    Number(outcome.probability, out);
    out->append(",\"routes\":[");
    const char* comma = "";
    for (const Route& route : outcome.routes) {
      out->append(comma).append("{\"arrival\":");
      comma = ",";
      Number(route.arrival, out);
      out->append(",\"completion_probability\":");
      Number(route.completion_probability, out);
      out->append(",\"destination\":").append(destinations_[route.destination]);
      out->append(",\"reward\":");
      Number(route.reward, out);
      out->append(",\"robot\":").append(robots_[route.robot]).push_back('}');
    }
    out->append("]}");
  }

 private:
  // As dump() writes a double: the shortest text that reads back the same, "null" when not
  // finite.
  static void Number(double value, std::string* out) {
    if (!std::isfinite(value)) {
      out->append("null");
      return;
    }
    std::array<char, 64> buffer;
    const char* end =
        nlohmann::detail::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
    out->append(buffer.data(), static_cast<std::size_t>(end - buffer.data()));
  }
  static void Integer(int value, std::string* out) { out->append(std::to_string(value)); }
  static void Point(const Eigen::Vector2d& p, std::string* out) {
    out->push_back('[');
    Number(p.x(), out);
    out->push_back(',');
    Number(p.y(), out);
    out->push_back(']');
  }
  // The names of `set`'s robots, in robot order (Names).
  void Names(RobotSet set, std::string* out) const {
    out->push_back('[');
    const char* comma = "";
    for (std::size_t i = 0; i < robots_.size(); ++i) {
      if (!Contains(set, static_cast<int>(i))) continue;
      out->append(comma).append(robots_[i]);
      comma = ",";
    }
    out->push_back(']');
  }
  // {name: value, ...} for `set`'s robots, keyed (and so ordered) by name.
  template <typename Value>
  void ObjectOf(RobotSet set, std::string* out, Value&& value) const {
    out->push_back('{');
    const char* comma = "";
    for (int i : by_name_) {
      if (!Contains(set, i)) continue;
      out->append(comma).append(robots_[i]).push_back(':');
      comma = ",";
      value(i);
    }
    out->push_back('}');
  }

  const Plan& plan_;
  std::vector<std::string> robots_, destinations_;
  std::vector<int> by_name_;
};

}  // namespace

void WriteJson(const Plan& plan, std::ostream& out) {
  // One member, or one array element, at a time into a buffer that is written out every
  // megabyte: the whole document of a large plan is tens of megabytes.
  constexpr std::size_t kChunk = 1 << 20;
  const ElementWriter writer(plan);
  std::string text = "{";
  const auto flush = [&] {
    if (text.size() < kChunk) return;
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    text.clear();
  };
  const char* separator = "\n";
  ForEachMember(plan, [&](const char* key, auto&& elements, bool is_array) {
    text.append(separator).append("  \"").append(key).append("\": ");
    separator = ",\n";
    if (!is_array) {
      elements([&](const auto& value) { text.append(ElementJson(plan, value).dump()); });
      return;
    }
    text.append("[");
    const char* item = "\n    ";
    bool any = false;
    elements([&](const auto& element) {
      text.append(item);
      using Element = std::decay_t<decltype(element)>;
      if constexpr (std::is_same_v<Element, BeliefNode>) {
        writer.Node(element, &text);
      } else if constexpr (std::is_same_v<Element, Outcome>) {
        writer.Outcome(element, &text);
      } else {
        text.append(element.dump());  // an array of values: none so far
      }
      item = ",\n    ";
      any = true;
      flush();
    });
    text.append(any ? "\n  ]" : "]");
  });
  text.append("\n}\n");
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
}

}  // namespace hedge

// Reading a saved plan back (docs/file-formats.md, "JSON output", "Reusing a plan"): the scenario
// from "input", the tree rebuilt from its finish orders, the policy from its waypoints, and the
// exact expected reward recomputed and compared with the file's. Nothing is re-planned.
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstddef>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "hedge/bound.h"
#include "hedge/evaluate.h"
#include "hedge/io/json.h"
#include "model/scenario_fields.h"
#include "model/scenario_rules.h"

namespace hedge {
namespace {

using Json = nlohmann::json;
using internal::Child;
using internal::Index;

constexpr std::size_t kMaxShownValueLength = 60;
// Before the first node that differs: a plan whose input was edited after planning.
constexpr std::string_view kTreeMismatch =
    "the plan's tree no longer matches its input (was the input edited after planning? plan "
    "it again); first difference: ";

// The value as the file holds it, short enough for a one-line message.
std::string Describe(const Json& value) {
  std::string text = internal::Printable(value.dump());
  if (text.size() > kMaxShownValueLength) text = text.substr(0, kMaxShownValueLength - 3) + "...";
  return text;
}

[[noreturn]] void Fail(const std::string& path, const Json& value, std::string_view rule) {
  throw PlanFileError(fmt::format("{} = {}: {}", path, Describe(value), rule));
}

const Json& Member(const Json& object, const std::string& path, std::string_view key) {
  if (!object.is_object()) Fail(path.empty() ? "(top level)" : path, object, "must be an object");
  const auto it = object.find(key);
  if (it == object.end()) throw PlanFileError(fmt::format("{}: missing", Child(path, key)));
  return *it;
}

const Json& Array(const Json& value, const std::string& path) {
  if (!value.is_array()) Fail(path, value, "must be a list");
  return value;
}

double Number(const Json& value, const std::string& path) {
  if (!value.is_number()) Fail(path, value, "must be a number");
  return value.get<double>();
}

std::int64_t Integer(const Json& value, const std::string& path) {
  if (!value.is_number_integer()) Fail(path, value, "must be an integer");
  return value.get<std::int64_t>();
}

const std::string& String(const Json& value, const std::string& path) {
  if (!value.is_string()) Fail(path, value, "must be a string");
  return value.get_ref<const std::string&>();
}

Eigen::Vector2d Point(const Json& value, const std::string& path) {
  if (!value.is_array() || value.size() != 2 || !value[0].is_number() || !value[1].is_number()) {
    Fail(path, value, "must be a list of 2 numbers");
  }
  return {value[0].get<double>(), value[1].get<double>()};
}

// One reader per field type (src/model/scenario_fields.h), each failing on the first problem.
template <typename T>
T ReadRecord(const Json& object, const std::string& path);
void ReadValue(const Json& value, const std::string& path, std::string& field) {
  field = String(value, path);
}
void ReadValue(const Json& value, const std::string& path, double& field) {
  field = Number(value, path);
}
void ReadValue(const Json& value, const std::string& path, FailureRate& field) {
  if (value.is_number()) {
    field = value.get<double>();
    return;
  }
  const Json& list = Array(value, path);
  field.pieces.clear();
  for (std::size_t p = 0; p < list.size(); ++p) {
    const std::string piece_path = Index(path, p);
    RatePiece& piece = field.pieces.emplace_back();
    piece.rate = Number(Member(list[p], piece_path, "rate"), Child(piece_path, "rate"));
    if (list[p].contains("until"))
      piece.until = Number(list[p]["until"], Child(piece_path, "until"));
  }
}
void ReadValue(const Json& value, const std::string& path, bool& field) {
  if (!value.is_boolean()) Fail(path, value, "must be true or false");
  field = value.get<bool>();
}
void ReadValue(const Json& value, const std::string& path, Eigen::Vector2d& field) {
  field = Point(value, path);
}
void ReadValue(const Json& value, const std::string& path, std::vector<double>& field) {
  const Json& list = Array(value, path);
  for (std::size_t j = 0; j < list.size(); ++j) field.push_back(Number(list[j], Index(path, j)));
}
void ReadValue(const Json& value, const std::string& path, FrameType& field) {
  try {
    field = ParseFrameType(String(value, path));
  } catch (const std::invalid_argument&) {
    Fail(path, value, "must be plane or geodetic");
  }
}
void ReadValue(const Json& value, const std::string& path, Frame& field) {
  field = ReadRecord<Frame>(value, path);
}
template <typename T>
void ReadValue(const Json& value, const std::string& path, std::vector<T>& records) {
  const Json& list = Array(value, path);
  for (std::size_t i = 0; i < list.size(); ++i) {
    records.push_back(ReadRecord<T>(list[i], Index(path, i)));
  }
}

template <typename T>
T ReadRecord(const Json& object, const std::string& path) {
  T record;
  internal::Fields<T>::Visit([&](const internal::FieldInfo& field, auto member) {
    if (field.in_plan == internal::Presence::kOptional) {
      // Plan files written before the field existed lack it: the struct's default.
      if (!object.is_object()) Fail(path, object, "must be an object");
      if (!object.contains(field.key)) return;
    }
    ReadValue(Member(object, path, field.key), Child(path, field.key), record.*member);
  });
  return record;
}

Scenario ReadInput(const Json& document) {
  const Json& input = Member(document, "", "input");
  if (!input.is_object()) Fail("input", input, "must be an object (the scenario)");
  Scenario scenario = ReadRecord<Scenario>(input, "input");
  if (std::string why; !scenario.frame.IsValid(&why)) throw PlanFileError("input." + why);
  if (const auto problems = internal::ProjectToPlane(scenario); !problems.empty()) {
    throw PlanFileError("input." + problems.front().message);
  }
  // The value rules name fields as the scenario file does; here they sit under "input".
  const std::vector<std::string> problems = internal::ScenarioProblems(scenario);
  if (!problems.empty()) {
    throw PlanFileError(fmt::format("input.{}", fmt::join(problems, "; input.")));
  }
  return scenario;
}

template <typename Items>
int IndexOfName(const Items& items, const std::string& name) {
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (items[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

// A robot set as the file names it: the robots of `set`, in index order.
Json RobotNames(const Scenario& scenario, RobotSet set) {
  Json names = Json::array();
  for (int i = 0; i < scenario.num_robots(); ++i) {
    if (Contains(set, i)) names.push_back(scenario.robots[i].name);
  }
  return names;
}

// The file's nodes must be the tree the input and its finish orders give, node for node.
void CheckNode(const Scenario& scenario, const BeliefNode& node, const Json& saved,
               const std::string& path) {
  const auto expect = [&](std::string_view key, const Json& recomputed) {
    const Json& value = Member(saved, path, key);
    if (value != recomputed) {
      Fail(Child(path, key), value,
           fmt::format("the input's tree has {} there", Describe(recomputed)));
    }
  };
  expect("id", node.id);
  expect("parent", node.parent < 0 ? Json(nullptr) : Json(node.parent));
  expect("checkpoint", node.checkpoint);
  expect("time", node.time);
  expect("kind", ToString(node.kind));
  expect("alive", RobotNames(scenario, node.alive));
  expect("dead", RobotNames(scenario, node.dead));
  // "finished" maps each finisher to its destination; who they are is checked here, where to
  // by the finish orders above.
  const Json& finished = Member(saved, path, "finished");
  if (!finished.is_object()) Fail(Child(path, "finished"), finished, "must be an object");
  Json finished_names = Json::array();
  for (int i = 0; i < scenario.num_robots(); ++i) {
    if (finished.contains(scenario.robots[i].name))
      finished_names.push_back(scenario.robots[i].name);
  }
  if (finished_names != RobotNames(scenario, node.finished) ||
      finished.size() != finished_names.size()) {
    Fail(Child(path, "finished"), finished,
         fmt::format("the input's tree has {} finished there",
                     Describe(RobotNames(scenario, node.finished))));
  }
}

// The finish orders of decision node `node` as the file gives them ("finishing": robot ->
// destination).
std::vector<FinishOrder> ReadFinishOrders(const Scenario& scenario, const BeliefNode& node,
                                          const Json& nodes) {
  const std::string path = Index("nodes", static_cast<std::size_t>(node.id));
  if (static_cast<std::size_t>(node.id) >= nodes.size()) {
    throw PlanFileError(fmt::format("{}nodes: the file has {} nodes, the input's tree has more",
                                    kTreeMismatch, nodes.size()));
  }
  // The file's node must be this decision node before its finish orders mean anything.
  try {
    CheckNode(scenario, node, nodes[node.id], path);
  } catch (const PlanFileError& e) {
    throw PlanFileError(fmt::format("{}{}", kTreeMismatch, e.what()));
  }
  const Json& finishing = Member(nodes[node.id], path, "finishing");
  if (!finishing.is_object()) Fail(Child(path, "finishing"), finishing, "must be an object");
  std::vector<FinishOrder> orders;
  for (const auto& [robot_name, destination_name] : finishing.items()) {
    const std::string at = Child(Child(path, "finishing"), robot_name);
    const int robot = IndexOfName(scenario.robots, robot_name);
    if (robot < 0 || !Contains(node.alive, robot)) {
      Fail(at, destination_name, fmt::format("'{}' is not a robot alive at this node", robot_name));
    }
    const int destination = IndexOfName(scenario.destinations, String(destination_name, at));
    if (destination < 0) Fail(at, destination_name, "not a destination of the input");
    orders.push_back({robot, destination});
  }
  return orders;
}

BeliefTree RebuildTree(const Scenario& scenario, const Json& nodes) {
  // The file's tree was within the planner's limits when it was planned; its own size bounds
  // the rebuilt one.
  BeliefTree::Options options;
  const auto size = static_cast<std::int64_t>(nodes.size());
  options.max_nodes = std::max(options.max_nodes, size);
  options.max_decision_nodes = std::max(options.max_decision_nodes, size);
  BeliefTree tree;
  try {
    tree = BeliefTree::Build(scenario, options, [&](const BeliefTree&, const BeliefNode& node) {
      return ReadFinishOrders(scenario, node, nodes);
    });
  } catch (const std::length_error& e) {
    throw PlanFileError(fmt::format("nodes: {}", e.what()));
  } catch (const std::invalid_argument& e) {
    // A finish order the model does not allow (two robots to one destination, a closed one).
    throw PlanFileError(fmt::format("nodes: finish orders: {}", e.what()));
  }
  try {
    for (const BeliefNode& node : tree.nodes()) {
      if (static_cast<std::size_t>(node.id) >= nodes.size()) break;
      CheckNode(scenario, node, nodes[node.id], Index("nodes", static_cast<std::size_t>(node.id)));
    }
    if (static_cast<std::size_t>(tree.num_nodes()) != nodes.size()) {
      throw PlanFileError(fmt::format("nodes: the file has {} nodes, the input's tree has {}",
                                      nodes.size(), tree.num_nodes()));
    }
  } catch (const PlanFileError& e) {
    throw PlanFileError(fmt::format("{}{}", kTreeMismatch, e.what()));
  }
  return tree;
}

Policy ReadPolicy(const Scenario& scenario, const BeliefTree& tree, const Json& nodes) {
  const int n = scenario.num_robots();
  Policy policy;
  policy.num_robots = n;
  policy.waypoints.assign(static_cast<std::size_t>(tree.num_decision_nodes()) * n,
                          Eigen::Vector2d::Zero());
  for (int id : tree.decision_nodes()) {
    const BeliefNode& node = tree.node(id);
    const std::string path = Child(Index("nodes", static_cast<std::size_t>(id)), "waypoints");
    const Json& waypoints =
        Member(nodes[id], Index("nodes", static_cast<std::size_t>(id)), "waypoints");
    for (int i = 0; i < n; ++i) {
      if (!Contains(node.alive, i)) continue;
      const std::string& name = scenario.robots[i].name;
      const Eigen::Vector2d written = Point(Member(waypoints, path, name), Child(path, name));
      if (std::string why; !IsValidPosition(scenario.frame, written, &why)) {
        Fail(Child(path, name), waypoints[name], why);
      }
      Eigen::Vector2d waypoint = scenario.frame.ToPlane(written);
      // docs/file-formats.md: a finisher's waypoint is its destination's position.
      if (const int d = tree.FinishDestination(id, i); d >= 0) {
        const Eigen::Vector2d& position = scenario.destinations[d].position;
        // Through degrees and back a geodetic position moves by nanometres.
        const double slack =
            scenario.frame.is_geodetic() ? 1e-6 : ReachTolerance(waypoint, position);
        if ((waypoint - position).norm() > slack) {
          Fail(Child(path, name), waypoints[name],
               fmt::format("{} finishes at {}, so its waypoint must be that destination's position "
                           "[{}, {}]",
                           name, scenario.destinations[d].name, position.x(), position.y()));
        }
        if (scenario.frame.is_geodetic()) waypoint = position;
      }
      policy.waypoint(node.decision_index, i) = waypoint;
    }
  }
  // Drivable: every waypoint within its reach disc, to the slack the simulator allows.
  if (std::string why; !IsDrivable(scenario, tree, policy, &why, DrivingSlack(policy))) {
    for (std::size_t at = why.find('\n'); at != std::string::npos; at = why.find('\n', at)) {
      why.replace(at, 1, "; ");
    }
    throw PlanFileError(fmt::format("nodes: waypoints out of reach: {}", why));
  }
  return policy;
}

// The bound the plan was written with ("bound": {"value", "method", "confidence", ...}): a
// measurement, kept as read (recomputing a sampled or stopped bound could differ). Plans
// written without one have none.
std::optional<Bound> ReadBound(const Json& document) {
  const auto found = document.find("bound");
  if (found == document.end() || found->is_null()) return std::nullopt;
  const Json& saved = *found;
  if (!saved.is_object()) Fail("bound", saved, "must be an object");
  Bound bound;
  bound.value = Number(Member(saved, "bound", "value"), "bound.value");
  if (!std::isfinite(bound.value)) Fail("bound.value", saved["value"], "must be finite");
  bound.method = String(Member(saved, "bound", "method"), "bound.method");
  if (bound.method != "clairvoyant-exact" && bound.method != "clairvoyant-sampled" &&
      bound.method != "clairvoyant-partial" && bound.method != "no-failure") {
    Fail("bound.method", saved["method"],
         "not a bound method of this hedge (clairvoyant-exact, clairvoyant-sampled, "
         "clairvoyant-partial or no-failure)");
  }
  if (const auto it = saved.find("confidence"); it != saved.end() && !it->is_null()) {
    const double confidence = Number(*it, "bound.confidence");
    // The only level hedge samples at: another would mean a different z below.
    if (confidence != kSampledBoundConfidence) {
      Fail("bound.confidence", *it, fmt::format("must be null or {}", kSampledBoundConfidence));
    }
    bound.confidence = confidence;
  }
  if (const auto it = saved.find("standard_error"); it != saved.end()) {
    bound.standard_error = Number(*it, "bound.standard_error");
    if (!(bound.standard_error >= 0.0) || !std::isfinite(bound.standard_error)) {
      Fail("bound.standard_error", *it, "must be a finite number >= 0");
    }
  }
  const auto count = [&](std::string_view key, std::int64_t& field) {
    if (const auto it = saved.find(key); it != saved.end()) {
      field = Integer(*it, Child("bound", key));
      if (field < 0) Fail(Child("bound", key), *it, "must be a count");
    }
  };
  count("samples", bound.num_samples);
  count("patterns", bound.num_patterns);
  if (const auto it = saved.find("no_failure_value"); it != saved.end()) {
    bound.no_failure_value = Number(*it, "bound.no_failure_value");
    if (!std::isfinite(bound.no_failure_value)) {
      Fail("bound.no_failure_value", *it, "must be finite");
    }
  }
  // The file has no mean: a sampled bound is its mean plus z = 1.645 standard errors unless
  // capped at the no-failure matching (docs/model.md "An upper bound"); the others are means.
  bound.mean = bound.value;
  if (bound.method == "clairvoyant-sampled" && bound.value < bound.no_failure_value) {
    bound.mean = bound.value - kSampledBoundZ * bound.standard_error;
  }
  return bound;
}

Planner::Summary ReadSummary(const Json& document) {
  Planner::Summary summary;
  const Json& saved = Member(document, "", "summary");
  const std::string& termination =
      String(Member(saved, "summary", "termination"), "summary.termination");
  try {
    summary.termination = ParsePlanTermination(termination);
  } catch (const std::invalid_argument&) {
    Fail("summary.termination", saved["termination"], "not a termination type of this hedge");
  }
  summary.message = String(Member(saved, "summary", "message"), "summary.message");
  // Plans written before the approximate method have no "method": they are exact.
  if (const auto it = saved.find("method"); it != saved.end()) {
    summary.method = String(*it, "summary.method");
  }
  // Counts and timings say how the plan was found; older or newer files may lack some.
  const auto count = [&](std::string_view key, int& field) {
    if (const auto it = saved.find(key); it != saved.end()) {
      const std::int64_t value = Integer(*it, Child("summary", key));
      if (value < 0 || value > std::numeric_limits<int>::max()) {
        Fail(Child("summary", key), *it, "must be a count");
      }
      field = static_cast<int>(value);
    }
  };
  const auto seconds = [&](std::string_view key, double& field) {
    if (const auto it = saved.find(key); it != saved.end())
      field = Number(*it, Child("summary", key));
  };
  count("iterations", summary.iterations);
  count("decision_nodes", summary.num_decision_nodes);
  count("waypoints", summary.num_waypoints);
  count("starts", summary.num_starts);
  count("alternations", summary.num_alternations);
  count("continuous_solves", summary.num_continuous_solves);
  seconds("tree_seconds", summary.tree_seconds);
  seconds("solve_seconds", summary.solve_seconds);
  seconds("total_seconds", summary.total_seconds);
  return summary;
}

// What the file says about the plan beyond its inputs and waypoints (node times,
// probabilities, positions and closed destinations, the outcomes and finishes with their
// routes) must be what they give: a program reading the file trusts those numbers as much as
// expected_reward. Numbers agree to `tolerance` relative, everything else exactly.
void CheckDerived(const Json& saved, const Json& recomputed, const std::string& path,
                  double tolerance) {
  const auto differs = [&] {
    Fail(path, saved, fmt::format("the input's plan has {} there", Describe(recomputed)));
  };
  if (recomputed.is_number()) {
    if (!saved.is_number()) differs();
    const double want = recomputed.get<double>();
    if (recomputed.is_number_integer() ? saved.get<double>() != want
                                       : !(std::abs(saved.get<double>() - want) <=
                                           tolerance * std::max(1.0, std::abs(want)))) {
      differs();
    }
  } else if (recomputed.is_array()) {
    if (!saved.is_array() || saved.size() != recomputed.size()) {
      Fail(path, saved, fmt::format("the input's plan has {} elements there", recomputed.size()));
    }
    for (std::size_t i = 0; i < saved.size(); ++i) {
      CheckDerived(saved[i], recomputed[i], Index(path, i), tolerance);
    }
  } else if (recomputed.is_object()) {
    if (!saved.is_object()) differs();
    // A member may be left out (older and other writers), never added or wrong.
    for (const auto& [key, value] : saved.items()) {
      const auto it = recomputed.find(key);
      if (it == recomputed.end()) Fail(Child(path, key), value, "not in the input's plan");
      CheckDerived(value, *it, Child(path, key), tolerance);
    }
  } else if (saved != recomputed) {
    differs();
  }
}

void CheckDerivedMembers(const Json& document, const Plan& plan, double tolerance) {
  const Json recomputed = ToJson(plan);
  const Json& nodes = document["nodes"];
  const Json& recomputed_nodes = recomputed["nodes"];
  for (std::size_t id = 0; id < nodes.size(); ++id) {
    for (const char* key : {"time", "probability", "positions", "closed"}) {
      // Optional: a program writing plans may leave them out, never get them wrong.
      if (const auto it = nodes[id].find(key); it != nodes[id].end()) {
        CheckDerived(*it, recomputed_nodes[id][key], Child(Index("nodes", id), key), tolerance);
      }
    }
  }
  for (const char* key : {"outcomes", "finishes", "scenario"}) {
    if (const auto it = document.find(key); it != document.end()) {
      CheckDerived(*it, recomputed[key], key, tolerance);
    }
  }
}

}  // namespace

Plan ReadPlanJson(const Json& document, double tolerance) {
  if (!document.is_object()) Fail("(top level)", document, "must be an object (a plan)");
  Plan plan;
  plan.scenario = ReadInput(document);
  const double saved_reward = Number(Member(document, "", "expected_reward"), "expected_reward");
  const Json& nodes = Array(Member(document, "", "nodes"), "nodes");
  plan.tree = RebuildTree(plan.scenario, nodes);
  plan.policy = ReadPolicy(plan.scenario, plan.tree, nodes);
  plan.summary = ReadSummary(document);
  plan.evaluation = Evaluate(plan.scenario, plan.tree, plan.policy);
  const double recomputed = plan.evaluation.expected_reward;
  if (!(std::abs(saved_reward - recomputed) <= tolerance * std::max(1.0, std::abs(recomputed)))) {
    throw PlanFileError(fmt::format(
        "expected_reward in file = {}, recomputed = {}: the plan does not match its input",
        saved_reward, recomputed));
  }
  plan.summary.expected_reward = recomputed;
  plan.bound = ReadBound(document);
  CheckDerivedMembers(document, plan, tolerance);
  return plan;
}

Plan ReadPlanJsonFile(const std::string& path, double tolerance) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw PlanFileError(fmt::format("{}: cannot read plan file: is a directory", path));
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    const int error = errno;
    throw PlanFileError(
        fmt::format("{}: cannot read plan file: {}", path, std::generic_category().message(error)));
  }
  std::ostringstream text;
  text << in.rdbuf();
  try {
    return ReadPlanJsonText(text.str(), tolerance);
  } catch (const PlanFileError& e) {
    throw PlanFileError(fmt::format("{}: {}", path, e.what()));
  }
}

Plan ReadPlanJsonText(std::string_view text, double tolerance) {
  Json document;
  try {
    document = Json::parse(text);
  } catch (const Json::exception& e) {
    // Not only parse_error: a number beyond a double ("1e400") is out_of_range (406).
    throw PlanFileError(fmt::format("not JSON: {}", e.what()));
  }
  return ReadPlanJson(document, tolerance);
}

}  // namespace hedge

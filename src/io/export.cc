// Exports of a plan (hedge/io/export.h): GeoJSON, a sampled trajectory CSV and ROS paths, all
// from one reading of the plan's motion (BranchMotion), so the three agree with each other and
// with the evaluator's routes.
#include "hedge/io/export.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "enum_names.h"
#include "hedge/frame.h"

namespace hedge {
namespace {

constexpr internal::EnumNames<ExportFormat, 3> kExportFormatNames = {{
    {ExportFormat::kGeoJson, "geojson"},
    {ExportFormat::kTrajectory, "trajectory"},
    {ExportFormat::kRosPath, "ros-path"},
}};
static_assert(internal::IsCompleteTable(kExportFormatNames));

// A trajectory past this many rows is almost surely a mistaken --rate (a mission of 1e6 time
// units at 10 Hz); the message says how to shrink it instead of filling the disk.
constexpr std::int64_t kMaxSamples = 20'000'000;

using Json = nlohmann::json;

Json Names(const Scenario& scenario, RobotSet set) {
  Json names = Json::array();
  for (int i = 0; i < scenario.num_robots(); ++i) {
    if (Contains(set, i)) names.push_back(scenario.robots[i].name);
  }
  return names;
}

// The index of `node` in tree.outcome_nodes() (ids ascending), or -1.
int OutcomeIndex(const BeliefTree& tree, int node) {
  const std::vector<int>& outcomes = tree.outcome_nodes();
  const auto it = std::lower_bound(outcomes.begin(), outcomes.end(), node);
  return it != outcomes.end() && *it == node ? static_cast<int>(it - outcomes.begin()) : -1;
}

bool IsLeaf(const BeliefNode& node) { return node.num_children == 0; }

void CheckLeaf(const Plan& plan, int leaf) {
  if (leaf < 0 || leaf >= plan.tree.num_nodes() || !IsLeaf(plan.tree.node(leaf))) {
    throw std::invalid_argument(fmt::format(
        "branch = {}: not a leaf of the plan's tree (its leaves are nodes without children, "
        "listed in the plan JSON's \"nodes\"; {} nodes)",
        leaf, plan.tree.num_nodes()));
  }
}

// Sample times 0, 1/rate, 2/rate, ... up to `end`, and `end` itself.
std::vector<double> SampleTimes(double end, double rate) {
  std::vector<double> times;
  const double slack = 1e-9 * std::max(1.0, end);
  for (std::int64_t i = 0;; ++i) {
    const double t = static_cast<double>(i) / rate;
    if (t > end + slack) break;
    times.push_back(t);
  }
  if (times.back() < end - slack) times.push_back(end);
  return times;
}

std::int64_t CountSamples(double end, double rate) {
  return static_cast<std::int64_t>(std::floor(end * rate)) + 2;
}

// The leaves the trajectory covers.
std::vector<int> TrajectoryBranches(const Plan& plan, const ExportOptions& options) {
  if (options.branch >= 0) {
    CheckLeaf(plan, options.branch);
    return {options.branch};
  }
  std::vector<int> leaves;
  for (const BeliefNode& node : plan.tree.nodes()) {
    if (IsLeaf(node) && node.probability >= options.min_probability) leaves.push_back(node.id);
  }
  return leaves;
}

int MostLikelyLeaf(const Plan& plan) {
  int best = -1;
  for (const BeliefNode& node : plan.tree.nodes()) {
    if (IsLeaf(node) && (best < 0 || node.probability > plan.tree.node(best).probability)) {
      best = node.id;
    }
  }
  return best;
}

std::string Trajectory(const Plan& plan, const ExportOptions& options) {
  const Scenario& scenario = plan.scenario;
  const Frame& frame = scenario.frame;
  const std::vector<int> leaves = TrajectoryBranches(plan, options);
  std::vector<std::vector<RobotMotion>> motions;
  std::int64_t samples = 0;
  for (int leaf : leaves) {
    motions.push_back(BranchMotion(plan, leaf));
    for (const RobotMotion& motion : motions.back()) {
      samples += CountSamples(motion.end_time, options.rate);
    }
    if (samples > kMaxSamples) {
      throw std::invalid_argument(fmt::format(
          "the trajectory would have more than {} rows ({} branches at rate {}): lower --rate, "
          "raise --min-probability or pick one --branch",
          kMaxSamples, leaves.size(), options.rate));
    }
  }
  std::string csv = frame.is_geodetic() ? "branch,robot,t,lat,lon\n" : "branch,robot,t,x,y\n";
  for (std::size_t b = 0; b < leaves.size(); ++b) {
    for (const RobotMotion& motion : motions[b]) {
      const std::string& name = scenario.robots[motion.robot].name;
      for (double t : SampleTimes(motion.end_time, options.rate)) {
        const Eigen::Vector2d p = frame.FromPlane(PositionAtTime(plan, motion, t));
        csv += fmt::format("{},{},{},{},{}\n", leaves[b], name, t, p.x(), p.y());
      }
    }
  }
  return csv;
}

// GeoJSON positions: [x, y] in the plane, [longitude, latitude] in a geodetic frame (RFC 7946
// section 3.1.1).
Json GeoPosition(const Frame& frame, const Eigen::Vector2d& planned) {
  const Eigen::Vector2d written = frame.FromPlane(planned);
  if (frame.is_geodetic()) return Json::array({written.y(), written.x()});
  return Json::array({written.x(), written.y()});
}

Json Feature(Json geometry, Json properties) {
  return {{"type", "Feature"},
          {"geometry", std::move(geometry)},
          {"properties", std::move(properties)}};
}

Json PointGeometry(const Frame& frame, const Eigen::Vector2d& p) {
  return {{"type", "Point"}, {"coordinates", GeoPosition(frame, p)}};
}

Json LineGeometry(const Frame& frame, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return {{"type", "LineString"},
          {"coordinates", Json::array({GeoPosition(frame, a), GeoPosition(frame, b)})}};
}

// The knowledge state of a node, as the plan JSON names it.
Json KnowledgeState(const Plan& plan, const BeliefNode& node) {
  const Scenario& scenario = plan.scenario;
  Json closed = Json::array();
  for (int d = 0; d < scenario.num_destinations(); ++d) {
    if (Contains(node.closed, d)) closed.push_back(scenario.destinations[d].name);
  }
  return {{"node", node.id},
          {"kind", ToString(node.kind)},
          {"checkpoint", node.checkpoint},
          {"time", node.time},
          {"probability", node.probability},
          {"alive", Names(scenario, node.alive)},
          {"finished", Names(scenario, node.finished)},
          {"dead", Names(scenario, node.dead)},
          {"closed", std::move(closed)}};
}

// Expected reward still to be counted from each node, given that it is reached: the
// evaluator's contributions summed over the node's subtree, over its probability.
std::vector<double> ExpectedRewardFrom(const Plan& plan) {
  const BeliefTree& tree = plan.tree;
  std::vector<double> total(tree.num_nodes(), 0.0);
  const auto add = [&](const Outcome& outcome) {
    for (int id = outcome.node; id >= 0; id = tree.node(id).parent) {
      total[id] += outcome.contribution;
    }
  };
  for (const Outcome& outcome : plan.evaluation.outcomes) add(outcome);
  for (const Outcome& outcome : plan.evaluation.finishes) add(outcome);
  for (const BeliefNode& node : tree.nodes()) {
    total[node.id] = node.probability > 0 ? total[node.id] / node.probability : 0.0;
  }
  return total;
}

std::string GeoJson(const Plan& plan) {
  const Scenario& scenario = plan.scenario;
  const BeliefTree& tree = plan.tree;
  const Frame& frame = scenario.frame;
  Json features = Json::array();
  for (const Robot& robot : scenario.robots) {
    features.push_back(
        Feature(PointGeometry(frame, robot.start),
                {{"feature", "start"}, {"robot", robot.name}, {"speed", robot.speed}}));
  }
  for (const Destination& destination : scenario.destinations) {
    features.push_back(
        Feature(PointGeometry(frame, destination.position), {{"feature", "destination"},
                                                             {"destination", destination.name},
                                                             {"reward", destination.reward}}));
  }
  const std::vector<double> expected = ExpectedRewardFrom(plan);
  for (int id : tree.decision_nodes()) {
    const BeliefNode& node = tree.node(id);
    const double next_time = scenario.CheckpointTime(node.checkpoint + 1);
    for (int i = 0; i < scenario.num_robots(); ++i) {
      if (!Contains(node.alive, i)) continue;
      const int d = tree.FinishDestination(id, i);
      const Eigen::Vector2d from = PositionAt(scenario, tree, plan.policy, id, i);
      const Eigen::Vector2d to =
          d >= 0 ? scenario.destinations[d].position : plan.policy.waypoint(node.decision_index, i);
      Json properties = KnowledgeState(plan, node);
      properties["feature"] = d >= 0 ? "finish" : "waypoint";
      properties["robot"] = scenario.robots[i].name;
      properties["destination"] = d >= 0 ? Json(scenario.destinations[d].name) : Json(nullptr);
      properties["until"] = next_time;
      properties["expected_reward"] = expected[id];
      features.push_back(Feature(LineGeometry(frame, from, to), std::move(properties)));
    }
  }
  for (const Outcome& outcome : plan.evaluation.outcomes) {
    const BeliefNode& node = tree.node(outcome.node);
    for (const Route& route : outcome.routes) {
      const Eigen::Vector2d from = PositionAt(scenario, tree, plan.policy, node.id, route.robot);
      Json properties = KnowledgeState(plan, node);
      properties["feature"] = "route";
      properties["robot"] = scenario.robots[route.robot].name;
      properties["destination"] = scenario.destinations[route.destination].name;
      properties["until"] = route.arrival;
      properties["reward"] = route.reward;
      properties["completion_probability"] = route.completion_probability;
      properties["expected_reward"] = expected[node.id];
      features.push_back(
          Feature(LineGeometry(frame, from, scenario.destinations[route.destination].position),
                  std::move(properties)));
    }
  }
  const Json collection = {{"type", "FeatureCollection"},
                           {"name", scenario.name},
                           {"frame", ToString(frame.type)},
                           {"expected_reward", plan.evaluation.expected_reward},
                           {"features", std::move(features)}};
  return collection.dump(1) + "\n";
}

// A float as `ros2 topic echo` prints one: always with a decimal point.
std::string RosNumber(double value) {
  std::string text = fmt::format("{}", value);
  if (text.find_first_of(".eEn") == std::string::npos) text += ".0";
  return text;
}

std::string RosStamp(double t, std::string_view indent) {
  double whole = std::floor(t);
  auto nanoseconds = static_cast<std::int64_t>(std::llround((t - whole) * 1e9));
  if (nanoseconds >= 1'000'000'000) whole += 1, nanoseconds -= 1'000'000'000;
  return fmt::format("{0}stamp:\n{0}  sec: {1}\n{0}  nanosec: {2}\n", indent,
                     static_cast<std::int64_t>(whole), nanoseconds);
}

std::string RosPaths(const Plan& plan, const ExportOptions& options) {
  const Scenario& scenario = plan.scenario;
  const int leaf = options.branch >= 0 ? options.branch : MostLikelyLeaf(plan);
  CheckLeaf(plan, leaf);
  std::string out;
  for (const RobotMotion& motion : BranchMotion(plan, leaf)) {
    const std::vector<double> times = SampleTimes(motion.end_time, options.rate);
    if (static_cast<std::int64_t>(times.size()) > kMaxSamples) {
      throw std::invalid_argument(
          fmt::format("the path of {} would have {} poses (more than {}): lower --rate",
                      scenario.robots[motion.robot].name, times.size(), kMaxSamples));
    }
    std::vector<Eigen::Vector2d> points;
    for (double t : times) points.push_back(PositionAtTime(plan, motion, t));
    // Heading: along the motion into each pose (out of it for the first), held while waiting.
    std::vector<double> yaw(points.size(), 0.0);
    double heading = 0.0;
    bool known = false;
    for (std::size_t s = 1; s < points.size(); ++s) {
      const Eigen::Vector2d step = points[s] - points[s - 1];
      if (step.norm() > 1e-12 * (1.0 + points[s].norm())) {
        heading = std::atan2(step.y(), step.x());
        if (!known) std::fill(yaw.begin(), yaw.begin() + static_cast<std::ptrdiff_t>(s), heading);
        known = true;
      }
      yaw[s] = heading;
    }
    out += fmt::format("# robot {}, branch {} (probability {}), frame {}\n",
                       scenario.robots[motion.robot].name, leaf, plan.tree.node(leaf).probability,
                       ToString(scenario.frame.type));
    out += "header:\n" + RosStamp(0.0, "  ") +
           fmt::format("  frame_id: {}\nposes:\n", options.ros_frame_id);
    for (std::size_t s = 0; s < points.size(); ++s) {
      out += "- header:\n" + RosStamp(times[s], "    ") +
             fmt::format("    frame_id: {}\n", options.ros_frame_id);
      out += fmt::format(
          "  pose:\n    position:\n      x: {}\n      y: {}\n      z: 0.0\n"
          "    orientation:\n      x: 0.0\n      y: 0.0\n      z: {}\n      w: {}\n",
          RosNumber(points[s].x()), RosNumber(points[s].y()), RosNumber(std::sin(yaw[s] / 2)),
          RosNumber(std::cos(yaw[s] / 2)));
    }
    out += "---\n";
  }
  return out;
}

}  // namespace

std::string_view ToString(ExportFormat format) {
  return internal::NameOf(kExportFormatNames, format);
}

ExportFormat ParseExportFormat(std::string_view text) {
  return internal::ParseName(kExportFormatNames, "export format", text);
}

bool ExportOptions::IsValid(std::string* why) const {
  auto fail = [why](std::string message) {
    if (why != nullptr) *why = std::move(message);
    return false;
  };
  if (!(std::isfinite(rate) && rate > 0)) {
    return fail(fmt::format("rate = {}: must be a positive number of samples per unit time", rate));
  }
  if (!(min_probability >= 0 && min_probability <= 1)) {
    return fail(fmt::format("min_probability = {}: must be in [0, 1]", min_probability));
  }
  if (branch < -1) return fail(fmt::format("branch = {}: must be a node id (>= 0)", branch));
  if (ros_frame_id.empty() || ros_frame_id.find_first_of(" \n\t:#") != std::string::npos) {
    return fail(
        fmt::format("ros_frame_id = '{}': must be a non-empty name without spaces, "
                    "':' or '#'",
                    ros_frame_id));
  }
  return true;
}

std::vector<RobotMotion> BranchMotion(const Plan& plan, int leaf) {
  CheckLeaf(plan, leaf);
  const Scenario& scenario = plan.scenario;
  const BeliefTree& tree = plan.tree;
  std::vector<int> path;
  for (int id = leaf; id >= 0; id = tree.node(id).parent) path.push_back(id);
  std::reverse(path.begin(), path.end());
  const BeliefNode& last = tree.node(leaf);
  const int outcome = OutcomeIndex(tree, leaf);

  std::vector<RobotMotion> motions;
  for (int i = 0; i < scenario.num_robots(); ++i) {
    RobotMotion motion;
    motion.robot = i;
    const double speed = scenario.robots[i].speed;
    bool ended = false;
    for (std::size_t p = 0; p + 1 < path.size() && !ended; ++p) {
      const BeliefNode& node = tree.node(path[p]);
      const BeliefNode& child = tree.node(path[p + 1]);
      if (!Contains(node.alive, i)) break;
      const Eigen::Vector2d from = PositionAt(scenario, tree, plan.policy, node.id, i);
      const int d = tree.FinishDestination(node.id, i);
      const Eigen::Vector2d to =
          d >= 0 ? scenario.destinations[d].position : plan.policy.waypoint(node.decision_index, i);
      if (Contains(child.dead, i)) {  // it failed during this interval
        motion.end_time = node.time;
        ended = true;
      } else if (d >= 0) {  // it finished on arrival and reported at the child's checkpoint
        const double arrival = node.time + (to - from).norm() / speed;
        motion.legs.push_back({node.time, arrival, from, to});
        motion.end_time = arrival;
        ended = true;
      } else {
        motion.legs.push_back({node.time, child.time, from, to});
        motion.end_time = child.time;
      }
    }
    if (!ended && Contains(last.alive, i)) {
      motion.end_time = last.time;
      if (outcome >= 0) {
        for (const Route& route : plan.evaluation.outcomes[outcome].routes) {
          if (route.robot != i) continue;
          motion.legs.push_back({last.time, route.arrival,
                                 PositionAt(scenario, tree, plan.policy, leaf, i),
                                 scenario.destinations[route.destination].position});
          motion.end_time = route.arrival;
        }
      }
    }
    motions.push_back(std::move(motion));
  }
  return motions;
}

Eigen::Vector2d PositionAtTime(const Plan& plan, const RobotMotion& motion, double t) {
  if (motion.legs.empty()) return plan.scenario.robots[motion.robot].start;
  if (t <= motion.legs.front().start) return motion.legs.front().from;
  const double speed = plan.scenario.robots[motion.robot].speed;
  for (const Leg& leg : motion.legs) {
    if (t > leg.end) continue;
    const Eigen::Vector2d step = leg.to - leg.from;
    const double length = step.norm();
    const double driven = (t - leg.start) * speed;
    if (driven >= length || length == 0) return leg.to;
    return leg.from + step * (driven / length);
  }
  return motion.legs.back().to;
}

std::string ExportPlan(const Plan& plan, ExportFormat format, const ExportOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument(why);
  switch (format) {
    case ExportFormat::kGeoJson:
      return GeoJson(plan);
    case ExportFormat::kTrajectory:
      return Trajectory(plan, options);
    case ExportFormat::kRosPath:
      return RosPaths(plan, options);
  }
  throw std::invalid_argument("unknown export format");
}

}  // namespace hedge

// Exports of a plan for the software that drives robots (docs/field-trials.md): GeoJSON for
// GIS and ground-control stations, a time-stamped trajectory CSV for controllers, and
// nav_msgs/msg/Path documents for ROS. Positions are in the scenario's frame (hedge/frame.h).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "hedge/planner.h"

namespace hedge {

enum class ExportFormat {
  kGeoJson,     // RFC 7946 FeatureCollection: starts, destinations, every leg of the tree
  kTrajectory,  // CSV branch,robot,t,x,y (lat,lon in geodetic frames) sampled in time
  kRosPath,     // one nav_msgs/msg/Path per robot for one branch, as `ros2 topic echo` prints
};
std::string_view ToString(ExportFormat format);  // "geojson", "trajectory", "ros-path"
// Inverse of ToString; throws std::invalid_argument naming the text and the formats.
ExportFormat ParseExportFormat(std::string_view text);

struct ExportOptions {
  // Samples per unit time of the trajectory and of the ROS paths (Hz when time is in seconds).
  double rate = 10.0;
  // The trajectory keeps the branches at least this likely (0: every branch).
  double min_probability = 0.0;
  // The branch (a leaf's node id) of the ROS paths, or of the trajectory when >= 0; -1: the
  // ROS paths follow the most likely branch, the trajectory every branch.
  int branch = -1;
  // header.frame_id of the ROS paths.
  std::string ros_frame_id = "map";

  // False (with the option and value in *why) if an option is out of range.
  bool IsValid(std::string* why) const;
};

// A branch: the path from the root to one leaf of the plan's tree, one outcome of the failures.
// Each robot's motion along it is a list of legs: from `from` at `start` it drives straight to
// `to` at full speed, then waits there until `end`.
struct Leg {
  double start = 0.0;
  double end = 0.0;
  Eigen::Vector2d from = Eigen::Vector2d::Zero();
  Eigen::Vector2d to = Eigen::Vector2d::Zero();
};
struct RobotMotion {
  int robot = -1;
  // Empty legs: the robot is at its start only at time 0 (it died in the first interval).
  std::vector<Leg> legs;
  // Where the robot's motion in this branch ends: its arrival at its destination, the last
  // checkpoint it was known alive at (a robot found dead), or the leaf's time (left idle).
  double end_time = 0.0;
};
// The planned motion of every robot along the branch ending at `leaf`, in the planning plane.
// A robot found dead at a checkpoint is followed up to the checkpoint before (the last time it
// was known to be alive). Throws std::invalid_argument when `leaf` is not a leaf of the tree.
std::vector<RobotMotion> BranchMotion(const Plan& plan, int leaf);
// Where the robot of `motion` is at time t (its start before the first leg, its last point
// after the end).
Eigen::Vector2d PositionAtTime(const Plan& plan, const RobotMotion& motion, double t);

// The export as text. Throws std::invalid_argument for invalid options or a `branch` that is
// not a leaf.
std::string ExportPlan(const Plan& plan, ExportFormat format, const ExportOptions& options);

}  // namespace hedge

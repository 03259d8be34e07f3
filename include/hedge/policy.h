// Policy: a waypoint for every robot alive at every decision node of a belief tree.
#pragma once

#include <algorithm>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "hedge/belief_tree.h"
#include "hedge/scenario.h"

namespace hedge {

struct Policy {
  int num_robots = 0;
  // waypoints[decision_index * num_robots + robot]: where the robot is at the next checkpoint
  // in that knowledge state. Entries of robots not alive at the node are unused.
  std::vector<Eigen::Vector2d> waypoints;
  // Optional, for baselines that do not follow docs/model.md's leaf rules: routes[outcome *
  // num_robots + robot] is the destination the robot drives to at that outcome (the index into
  // tree.outcome_nodes()), or -1 for none; each must be open there and distinct. Empty: the
  // lone survivor takes its best destination and the survivors the optimal assignment.
  std::vector<int> routes;

  Eigen::Vector2d& waypoint(int decision_index, int robot) {
    return waypoints[static_cast<std::size_t>(decision_index) * num_robots + robot];
  }
  const Eigen::Vector2d& waypoint(int decision_index, int robot) const {
    return waypoints[static_cast<std::size_t>(decision_index) * num_robots + robot];
  }
};

// Where `robot` is at the checkpoint of `node`: its start at the root, else the waypoint its
// parent decision node gave it.
Eigen::Vector2d PositionAt(const Scenario& scenario, const BeliefTree& tree, const Policy& policy,
                           int node, int robot);

// Rounding slack for "b is within reach of a": a few ulps of the coordinates' size, so that
// missions far from the origin (coordinates of 1e6) are not refused for rounding.
inline double ReachTolerance(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return 16 * std::numeric_limits<double>::epsilon() *
         (1.0 + std::max(a.cwiseAbs().maxCoeff(), b.cwiseAbs().maxCoeff()));
}

// Radius of the disc `robot` can reach between the checkpoint of decision node `node` and the
// next one.
double ReachRadius(const Scenario& scenario, const BeliefTree& tree, int node, int robot);

// True if `policy` fits `tree` and `scenario` (the same robots and destinations, one waypoint
// per alive robot per decision node, and routes, when given, one per robot per outcome, each
// open there and distinct); if not, *why (unless null) says what does not, naming the field and
// its value. Everything that reads a policy checks this first, so a mismatch is an error, never
// a read out of bounds.
bool PolicyFits(const Scenario& scenario, const BeliefTree& tree, const Policy& policy,
                std::string* why);

// True if the policy can be driven: every waypoint inside its reach disc and every finish
// order's destination reachable before the next checkpoint (beyond `tolerance`). Otherwise
// false, with one line per problem in *why (when given). Throws std::invalid_argument if the
// policy does not fit the tree.
bool IsDrivable(const Scenario& scenario, const BeliefTree& tree, const Policy& policy,
                std::string* why, double tolerance = 1e-9);

// How far past its reach disc a waypoint may lie and still count as drivable outside the
// planner: the rounding of coordinates written to a file and read back (relative 1e-9 of the
// largest waypoint coordinate), and at least 1e-6 for waypoints put on the rim of their disc.
// The plan reader and the simulator both use it, so that a plan the reader accepts is one the
// simulator drives.
double DrivingSlack(const Policy& policy);

// A tree together with a policy on it. Finish orders shape the tree (a finisher leaves it), so
// policies that finish early are built with their tree.
struct PolicyTree {
  BeliefTree tree;
  Policy policy;
};

// What one alive robot does at a decision node: drive to `waypoint`, or, when
// finish_destination >= 0, drive to that destination and finish there before the next
// checkpoint (then `waypoint` is ignored).
struct Move {
  Eigen::Vector2d waypoint = Eigen::Vector2d::Zero();
  int finish_destination = -1;
};

// Decides the moves at one decision node. `positions[robot]` is where each alive robot is at the
// node's checkpoint; `moves` has one entry per robot, only alive robots' entries are read.
using MoveRule =
    std::function<void(const BeliefTree& tree, const BeliefNode& node,
                       const std::vector<Eigen::Vector2d>& positions, std::vector<Move>& moves)>;

// Builds the tree and the policy together, calling `rule` at every decision node, parents
// first. Throws like BeliefTree::Build, and std::invalid_argument for a move out of reach.
PolicyTree BuildPolicy(const Scenario& scenario, const BeliefTree::Options& options,
                       const MoveRule& rule);

// Each alive robot heads straight for `target[robot]` at full speed and finishes there on
// arrival (a finish order in the interval it arrives in); the thesis' never-switch paths.
// A robot with target -1 stays where it is.
PolicyTree StraightPolicy(const Scenario& scenario, const std::vector<int>& target,
                          const BeliefTree::Options& options = {});

// The move that heads `robot` at `node` from `from` straight for `destination` at full speed:
// a finish order if it gets there before the next checkpoint and the destination is not in
// *taken (which then gains it), else the farthest waypoint along the way (the destination
// itself, to wait there, when it is taken). Building block for rule-based policies.
Move HeadFor(const Scenario& scenario, const BeliefTree& tree, const BeliefNode& node, int robot,
             const Eigen::Vector2d& from, int destination, DestinationSet* taken);

}  // namespace hedge

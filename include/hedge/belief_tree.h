// BeliefTree: the knowledge states of MODEL.md ("The belief tree"), built once from a scenario.
// Pure data: no optimisation happens here.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "hedge/scenario.h"

namespace hedge {

// A set of robots as a bit mask: bit i is robot i. Scenarios have at most 32 robots.
using RobotSet = std::uint32_t;

inline bool Contains(RobotSet set, int robot) { return (set >> robot) & 1u; }
int Count(RobotSet set);

enum class NodeKind {
  kDecision,      // two or more robots alive before the last checkpoint: waypoints are chosen
  kLoneSurvivor,  // exactly one robot alive: it drives to its best destination
  kFinal,         // last checkpoint, two or more alive: the optimal assignment
  kNoSurvivor,    // nobody alive: nothing more is earned
};
std::string_view ToString(NodeKind kind);
// Inverse of ToString; throws std::invalid_argument naming the text.
NodeKind ParseNodeKind(std::string_view text);

struct BeliefNode {
  int id = 0;
  int parent = -1;
  // j: the node is the knowledge state at tau_j (0 for the root).
  int checkpoint = 0;
  double time = 0.0;
  // Probability of reaching this knowledge state.
  double probability = 1.0;
  RobotSet alive = 0;
  RobotSet dead = 0;
  RobotSet finished = 0;
  NodeKind kind = NodeKind::kNoSurvivor;
  // Children occupy ids [first_child, first_child + num_children).
  int first_child = -1;
  int num_children = 0;
  // Index among decision nodes (into a Policy), or -1 for a leaf.
  int decision_index = -1;
};

class BeliefTree {
 public:
  struct Options {
    // Refuse to build trees with more decision nodes than this (memory and solve time grow
    // with it); raise it for large n or k on a bigger machine.
    std::int64_t max_decision_nodes = 2'000'000;
  };

  // Throws std::invalid_argument if the scenario is invalid, and std::length_error with the
  // size and the limit when the tree would exceed options.max_decision_nodes.
  static BeliefTree Build(const Scenario& scenario, const Options& options);
  static BeliefTree Build(const Scenario& scenario) { return Build(scenario, Options{}); }

  const std::vector<BeliefNode>& nodes() const { return nodes_; }
  const BeliefNode& node(int id) const { return nodes_[id]; }
  int num_nodes() const { return static_cast<int>(nodes_.size()); }
  int num_robots() const { return num_robots_; }
  // Decision node ids in order of decision_index (parents before children).
  const std::vector<int>& decision_nodes() const { return decision_nodes_; }
  int num_decision_nodes() const { return static_cast<int>(decision_nodes_.size()); }
  // Leaves with at least one survivor, in id order: where the remaining routes are fixed.
  const std::vector<int>& outcome_nodes() const { return outcome_nodes_; }

 private:
  int num_robots_ = 0;
  std::vector<BeliefNode> nodes_;
  std::vector<int> decision_nodes_;
  std::vector<int> outcome_nodes_;
};

// Tree size without building it, for the planner's limit and `hedge plan --dry-run`.
// Saturates at INT64_MAX.
struct TreeSize {
  std::int64_t nodes = 0;
  std::int64_t decision_nodes = 0;
};
TreeSize EstimateTreeSize(int num_robots, int num_checkpoints);

}  // namespace hedge

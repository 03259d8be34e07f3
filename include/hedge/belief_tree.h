// BeliefTree: the knowledge states of docs/model.md ("The belief tree"), built once from a
// scenario. Pure data: no optimisation happens here.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "hedge/scenario.h"

namespace hedge {

// A set of robots as a bit mask: bit i is robot i. So a belief tree holds at most 32 robots
// and 64 destinations (larger teams: the approximate method, hedge/approximate.h).
using RobotSet = std::uint32_t;
inline constexpr int kMaxTreeRobots = 32;
inline constexpr int kMaxTreeDestinations = 64;

inline bool Contains(RobotSet set, int robot) { return (set >> robot) & 1u; }
int Count(RobotSet set);

// A set of destinations as a bit mask: bit d is destination d. At most 64 destinations.
using DestinationSet = std::uint64_t;
inline bool Contains(DestinationSet set, int destination) { return (set >> destination) & 1u; }

// The set of the first `count` members (every robot: FullSet(n); every destination:
// FullSet<DestinationSet>(m)), for count from 0 to the set's width.
template <typename Set = RobotSet>
constexpr Set FullSet(int count) {
  return count >= static_cast<int>(8 * sizeof(Set)) ? ~Set{0} : (Set{1} << count) - 1;
}

// At a decision node: `robot` drives straight to `destination` and finishes there on arrival,
// before the next checkpoint (docs/model.md "How the robots move and decide").
struct FinishOrder {
  int robot = -1;
  int destination = -1;
};

enum class NodeKind {
  kDecision,           // two or more robots alive before the last checkpoint: waypoints are chosen
  kLoneSurvivor,       // exactly one robot alive: it drives to its best destination
  kFinal,              // two or more alive at the last checkpoint: the optimal assignment
  kNoSurvivor,         // nobody alive: nothing more is earned
  kNoOpenDestination,  // two or more alive before the last checkpoint but every destination
                       // closed: nothing more is earned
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
  // alive: alive and unfinished; finished: reported a completed destination; dead: known dead.
  RobotSet alive = 0;
  RobotSet dead = 0;
  RobotSet finished = 0;
  // Decision nodes: the alive robots sent to finish during the next interval (the rest get
  // waypoints). A finisher that survives the interval is finished in the child.
  RobotSet finishing = 0;
  // Destinations reported completed: closed to everyone below this node. A destination whose
  // finisher died before reporting stays open.
  DestinationSet closed = 0;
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
    // with it); raise it for large n or k on a bigger machine. A tree has at least 4 nodes
    // per decision node (exactly about 4 with two robots), so with max_nodes' default this
    // binds first for long two-robot trees and max_nodes for larger teams.
    std::int64_t max_decision_nodes = 200'000;
    // Refuse trees with more nodes in all (leaves included: they grow as 2^n per checkpoint)
    // than this; about 100 bytes each, and every one is visited by every solve.
    std::int64_t max_nodes = 1'000'000;

    // True if a tree for `num_robots` robots and `num_checkpoints` checkpoints fits both
    // limits; if not, *why (unless null) names the size and the limit it exceeds.
    bool IsValid(int num_robots, int num_checkpoints, std::string* why) const;
  };

  // Who is sent to finish where at a decision node. Called once per decision node, in
  // breadth-first order, with the tree built so far (the node and all its ancestors are in it).
  // Orders must name distinct robots alive at the node and distinct destinations open there.
  using FinishRule =
      std::function<std::vector<FinishOrder>(const BeliefTree& partial, const BeliefNode& node)>;

  // Throws ScenarioError (every problem) if the scenario is invalid, std::invalid_argument if a
  // finish order is not allowed,
  // and std::length_error with the size and the limit when the tree would exceed
  // options.max_decision_nodes. Without a rule nobody finishes before the last checkpoint.
  static BeliefTree Build(const Scenario& scenario, const Options& options,
                          const FinishRule& finish_rule = {});
  static BeliefTree Build(const Scenario& scenario) { return Build(scenario, Options{}); }
  // The subtree below knowledge state `state` (a node of a tree of `scenario`) as a tree of its
  // own: its root has the state's checkpoint, probability and robot and destination sets, and
  // its nodes are numbered afresh. So a search can re-plan one subtree without building the
  // whole tree (a robot finished above `state` has no FinishedDestination here). Throws like
  // Build.
  static BeliefTree BuildBelow(const Scenario& scenario, const Options& options,
                               const BeliefNode& state, const FinishRule& finish_rule = {});

  const std::vector<BeliefNode>& nodes() const { return nodes_; }
  const BeliefNode& node(int id) const { return nodes_[id]; }
  int num_nodes() const { return static_cast<int>(nodes_.size()); }
  int num_robots() const { return num_robots_; }
  int num_checkpoints() const { return num_checkpoints_; }
  // Decision node ids in order of decision_index (parents before children).
  const std::vector<int>& decision_nodes() const { return decision_nodes_; }
  int num_decision_nodes() const { return static_cast<int>(decision_nodes_.size()); }
  // Leaves with at least one survivor, in id order: where the remaining routes are fixed.
  const std::vector<int>& outcome_nodes() const { return outcome_nodes_; }

  // The destination `robot` is sent to finish at from decision node `node`, or -1.
  int FinishDestination(int node, int robot) const;
  // The destination a robot finished at `node` (Contains(node.finished, robot)) was sent to
  // finish at, by the decision node above it that ordered it; -1 if it has not finished.
  int FinishedDestination(int node, int robot) const;
  // The child of decision node `node` in which exactly `survivors` (a subset of its alive
  // robots) are still alive, finished or not; -1 if `survivors` is not such a subset.
  int ChildWithSurvivors(int node, RobotSet survivors) const;
  // Destinations not closed at `node`.
  DestinationSet OpenDestinations(int node) const;
  int num_destinations() const { return num_destinations_; }

  // Replaces the finish orders at decision node `node` of the last interval. Its children are
  // leaves whatever the orders, so the tree keeps its shape and every node its id; only the
  // children's fields change, and outcome_nodes() (the indices of outcomes after the node's
  // children shift when a child gains or loses its survivors). A search over finish orders
  // changes one node per trial, where rebuilding the whole tree cost O(tree) a trial (10 robots
  // x 2 checkpoints: two thirds of the plan). Throws std::invalid_argument, leaving the tree as
  // it was, for a node before the last interval or an order Build would refuse.
  void SetLastFinishOrders(int node, const std::vector<FinishOrder>& orders);

 private:
  int num_robots_ = 0;
  int num_destinations_ = 0;
  int num_checkpoints_ = 0;
  void ApplyFinishOrders(int node, const std::vector<FinishOrder>& orders);
  // The fields of a child of decision node `parent` (its orders applied) with `survivors` alive
  // that depend on the orders: alive, finished and closed. Build and SetLastFinishOrders both.
  void SetOrderedFields(const BeliefNode& parent, RobotSet survivors, BeliefNode* child) const;
  static BeliefTree BuildFrom(const Scenario& scenario, const Options& options, BeliefNode root,
                              const FinishRule& finish_rule);
  // finish_destination_[decision_index * num_robots + robot], -1 when not finishing.
  std::vector<int> finish_destination_;
  std::vector<BeliefNode> nodes_;
  std::vector<int> decision_nodes_;
  std::vector<int> outcome_nodes_;
};

// Tree size without building it, for the planner's limit and `hedge plan --dry-run`: exact when
// nobody finishes before the last checkpoint, an upper bound otherwise (finishers leave the
// tree). Saturates at INT64_MAX.
struct TreeSize {
  std::int64_t nodes = 0;
  std::int64_t decision_nodes = 0;
};
TreeSize EstimateTreeSize(int num_robots, int num_checkpoints);

}  // namespace hedge

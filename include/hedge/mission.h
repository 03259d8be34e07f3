// The policy at execution time (docs/model.md "The policy at execution time"): the state of a
// running mission at a checkpoint, the remaining mission as a scenario of its own, and the
// policies that answer "where does each robot go now?" from a state. Index vectors, not
// RobotSet bit masks: a mission state works for 100+ robots.
#pragma once

#include <map>
#include <string>
#include <string_view>
#include <tuple>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "hedge/belief_tree.h"
#include "hedge/policy.h"
#include "hedge/scenario.h"
#include "hedge/stop_condition.h"

namespace hedge {

// A mission state at checkpoint tau_j: what the team knows after the exchange there.
struct MissionState {
  int checkpoint = 0;                         // j; 0 = the start
  std::vector<int> alive;                     // robots alive and unfinished, ascending
  std::vector<std::pair<int, int>> finished;  // (robot, destination) reported finished,
                                              // ascending by robot
  std::vector<int> closed;                    // destinations closed (reported completed),
                                              // ascending; includes the finished ones'
  std::vector<Eigen::Vector2d> positions;     // one per robot of the scenario; read for alive
  // Every problem, one per line, naming the field and value (unknown index, robot both
  // alive and finished, checkpoint past the last, a non-finite position, ...).
  bool IsValid(const Scenario& scenario, std::string* why) const;
};
// The start: checkpoint 0, everyone alive at its start, nothing closed.
MissionState InitialState(const Scenario& scenario);

// What one robot does until the next checkpoint.
enum class OrderKind {
  kWaypoint,     // drive to `position`, be there at tau_{j+1}
  kFinish,       // drive to `destination` and finish there before tau_{j+1}
  kDestination,  // the route is fixed (lone survivor, last checkpoint): drive to `destination`
  kIdle,         // stay (not alive, or nothing worth driving to)
};
// "waypoint", "finish", "destination", "idle".
std::string_view ToString(OrderKind kind);
// Inverse of ToString; throws std::invalid_argument naming the text.
OrderKind ParseOrderKind(std::string_view text);

struct Order {
  OrderKind kind = OrderKind::kIdle;
  Eigen::Vector2d position = Eigen::Vector2d::Zero();  // kWaypoint: where to be at tau_{j+1}
  int destination = -1;  // kFinish / kDestination: the destination index
};
struct Orders {
  int checkpoint = 0;
  double time = 0.0;  // tau_j
  // Expected total counted reward of the completions still to come (absolute-time rewards
  // M_d - c * t_abs), for the policy that produced the orders from this state on.
  double expected_reward = 0.0;
  std::string method;         // "plan", "exact", "approximate"
  std::vector<Order> orders;  // one per robot of the scenario; kIdle for robots
                              // not alive (and for idle alive robots)
};

// The remaining mission from a state, a scenario in its own right: robots = the alive
// unfinished ones starting at their positions (same speed, rate), destinations = the open
// ones with reward M_d - c * tau_j (so its plan values equal the original's absolute-time
// rewards), checkpoints = those after tau_j shifted by -tau_j, same time cost and
// robots_may_idle, name "<name>@tau_j". Index maps back to the original scenario. When no
// robot is alive or no destination is open, nothing remains: `scenario` has no robots or no
// destinations (it is then not a valid scenario; Empty() says so).
struct RemainingMission {
  Scenario scenario;
  std::vector<int> robots;        // remaining robot r is original robot robots[r]
  std::vector<int> destinations;  // remaining destination d is original destinations[d]
  double time_offset = 0.0;       // tau_j
  int checkpoint_offset = 0;      // j: remaining checkpoint i is original checkpoint i + j
  bool Empty() const { return robots.empty() || destinations.empty(); }
};
// Throws ScenarioError (every problem) for an invalid state.
RemainingMission Remaining(const Scenario& scenario, const MissionState& state);

// Orders computed on remaining.scenario (its indices, its times) in the original scenario's
// terms: robots and destinations mapped back, checkpoint and time shifted by the offsets, one
// order per robot of `original` (kIdle for the robots not in the remaining mission).
Orders ToOriginal(const Scenario& original, const RemainingMission& remaining,
                  const Orders& orders);

// The state at a node of a (tree, policy) -- positions from the parent's waypoints (the
// robots not alive keep their start).
MissionState StateAt(const Scenario& scenario, const BeliefTree& tree, const Policy& policy,
                     int node);

// A policy decided at execution time: non-anticipative and deterministic.
class MissionPolicy {
 public:
  virtual ~MissionPolicy() = default;
  // Orders from `state` until the next checkpoint. Throws ScenarioError for a state the
  // policy cannot answer (naming what differs).
  virtual Orders Next(const MissionState& state) const = 0;
  // As Next, a policy that searches (the exact and approximate methods) cutting its search short
  // once `stop` fires, so that a caller who no longer needs the decision (a simulation being
  // stopped) is not kept waiting; orders returned after `stop` fired may be worse than Next's.
  // By default the whole of Next.
  virtual Orders Next(const MissionState& state, const StopCondition& stop) const {
    static_cast<void>(stop);
    return Next(state);
  }
};

// Looks a state up in a saved plan (tree + policy); refuses states / positions the plan
// cannot reach, naming the first difference. expected_reward = the plan's subtree value,
// conditional on reaching the node (the evaluator's contributions below it / its probability).
class PlanPolicy : public MissionPolicy {
 public:
  struct Options {
    // How far (Euclidean) an alive robot's position may be from the plan's at the node.
    double position_tolerance = 1e-6;
    // The method recorded in the orders.
    std::string method = "plan";
  };

  // Copies the three; throws std::invalid_argument if the policy does not fit the tree.
  PlanPolicy(Scenario scenario, BeliefTree tree, Policy policy, Options options);
  PlanPolicy(Scenario scenario, BeliefTree tree, Policy policy)
      : PlanPolicy(std::move(scenario), std::move(tree), std::move(policy), Options{}) {}

  // The orders of the plan node of `state` (NodeOf). A lone survivor whose route the plan
  // fixed at an earlier checkpoint keeps it: its state at a later checkpoint (still driving,
  // at the point of its route where it is then) gets that route again, worth the drive's
  // expected reward from there. With nobody alive or nothing open, every order is kIdle.
  using MissionPolicy::Next;
  Orders Next(const MissionState& state) const override;
  // As Next, comparing only the positions of the robots r with (*compare_position)[r].
  Orders Next(const MissionState& state, const std::vector<bool>* compare_position) const;

  // The plan node of `state` (the knowledge state at its checkpoint, positions within the
  // tolerance); with `compare_position` given, only robots r with compare_position[r] have
  // their positions compared (the others take the plan's). Throws ScenarioError naming the
  // first difference when no node matches.
  int NodeOf(const MissionState& state, const std::vector<bool>* compare_position = nullptr) const;
  // The orders of a plan node.
  Orders OrdersAt(int node) const;
  // The plan's expected reward from `node` on, conditional on reaching it.
  double ValueFrom(int node) const { return value_from_[node]; }

  const Scenario& scenario() const { return scenario_; }
  const BeliefTree& tree() const { return tree_; }
  const Policy& policy() const { return policy_; }

 private:
  // (checkpoint, alive, finished (robot, destination), closed): the knowledge state.
  using Key = std::tuple<int, std::vector<int>, std::vector<std::pair<int, int>>, std::vector<int>>;
  Scenario scenario_;
  BeliefTree tree_;
  Policy policy_;
  Options options_;
  std::map<Key, std::vector<int>> nodes_by_key_;  // several nodes when deaths came at other times
  std::vector<double> value_from_;                // per node
  std::vector<std::vector<int>> route_;           // per node: leaf routes per robot, else empty
  // Lone-survivor leaves before the last checkpoint, by (alive, finished, closed).
  std::map<std::tuple<std::vector<int>, std::vector<std::pair<int, int>>, std::vector<int>>,
           std::vector<int>>
      lone_leaves_;
  // The orders of a lone survivor still on the route a leaf before state.checkpoint fixed;
  // false if no such leaf matches.
  bool FollowFixedRoute(const MissionState& state, const std::vector<bool>* compare_position,
                        Orders* orders) const;
};

}  // namespace hedge

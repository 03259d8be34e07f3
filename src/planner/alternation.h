// Alternation: "fix the discrete choices, optimise the waypoints, re-derive the choices" on a
// fixed tree, with what it needs (one robot's improvement step, Repair, rebuilding a tree with
// other finish orders).
#pragma once

#include <map>
#include <vector>

#include "model/evaluate_internal.h"
#include "hedge/belief_tree.h"
#include "hedge/planner.h"
#include "hedge/policy.h"
#include "hedge/scenario.h"
#include "planner/surrogate.h"

namespace hedge::internal {

// For each robot, the outcomes in the scope in which it is the lone survivor: there its
// destination is a free choice among the open ones.
std::vector<std::vector<int>> LoneOutcomesOf(const BeliefTree& tree, const Scope& scope);

// What one robot's improvement step works on in a scope, which no round changes: its free
// waypoints (FreeWaypointsOf; where the scope's root has it is outside the scope) and its
// lone-survivor outcomes. Made once for an alternation, not in every round (each is a pass over
// the scope).
struct RobotScope {
  FreeWaypoints free;
  std::vector<int> lone;
};
std::vector<RobotScope> RobotScopesOf(const Scenario& scenario, const BeliefTree& tree,
                                      const Policy& policy, const Scope& scope);

// One robot's best waypoints with the choices of every outcome shared with others held fixed.
// Its own lone-survivor choices are enumerated when few (Options::max_enumerated_choices),
// else searched with bounded cost when `search_lone`, else taken from `choices` as given.
// Updates policy and choices; returns nothing (the caller re-evaluates).
void ImproveRobot(const Scenario& scenario, const BeliefTree& tree, const Planner::Options& options,
                  int robot, const RobotScope& mine, const Scope& scope, Choices* choices,
                  Policy* policy, SolveStats* stats, bool search_lone = false);

// The options of a screening solve, which only has to rank discrete candidates (lone-survivor
// patterns, finish orders): no enumeration, solves to 1e-10 and at most 100 L-BFGS iterations.
// The last digits cost most of the iterations (a waypoint held at a destination or on a
// finish-reach bound is a kink L-BFGS crawls along), and no candidate worth having is better by
// less than that; the winner is solved again with the full options.
Planner::Options ScreeningOptions(const Planner::Options& options);

// The survivor sets along the path from the root to `node`: the same knowledge state in two
// trees built with different finish orders has the same key.
std::vector<RobotSet> KeyOf(const BeliefTree& tree, int node);

using OrdersByKey = std::map<std::vector<RobotSet>, std::vector<FinishOrder>>;

// The finish orders at decision node `node`, by robot.
std::vector<FinishOrder> OrdersAt(const BeliefTree& tree, int node);

// Every finish order of the tree, by knowledge state.
OrdersByKey OrdersOf(const BeliefTree& tree);

// Makes the policy drivable after a continuous solve: top-down, each waypoint is moved into its
// reach disc and into reach of every destination its robot is sent to finish at one step
// below (alternating projections onto the discs). False if some finish order cannot be kept.
bool Repair(const Scenario& scenario, const BeliefTree& tree, const Scope& scope, Policy* policy);

// What one alternation round or subtree restart can change, saved and put back at the scope's
// size: a subtree search alternates thousands of small scopes of a large tree, and whole-policy
// copies per round made 8 robots x 2 checkpoints spend a quarter of its time in memmove.
std::vector<Eigen::Vector2d> ScopeWaypoints(const BeliefTree& tree, const Policy& policy,
                                            const Scope& scope);
void SetScopeWaypoints(const BeliefTree& tree, const std::vector<Eigen::Vector2d>& saved,
                       const Scope& scope, Policy* policy);

// The moves Rebuild gives the alive robots at decision node `node` (at `positions`): each
// heads for targets[robot], moved into its reach disc, unless `wanted` (when given) sends it to
// finish at a destination in reach that no earlier order there took.
void CarriedMoves(const Scenario& scenario, const BeliefTree& tree, const BeliefNode& node,
                  const std::vector<Eigen::Vector2d>& positions,
                  const std::vector<Eigen::Vector2d>& targets,
                  const std::vector<FinishOrder>* wanted, std::vector<Move>& moves);

// What Rebuild does to decision node `id` of the last interval when its orders become `wanted`,
// done in place (BeliefTree::SetLastFinishOrders): the tree and the other waypoints stay.
void SetLastOrders(const Scenario& scenario, int id, const std::vector<FinishOrder>& wanted,
                   PolicyTree* pt);

// Rebuilds the tree with `orders` (dropping any that is out of reach), carrying over the
// waypoints of every knowledge state that both trees have.
PolicyTree Rebuild(const Scenario& scenario, const Planner::Options& options,
                   const PolicyTree& from, const OrdersByKey& orders);

// The scenario with the robots alive at decision node `node` of `pt` starting where they are
// there: the scenario of a tree built below the node (BeliefTree::BuildBelow).
Scenario ScenarioBelow(const Scenario& scenario, const PolicyTree& pt, int node);

// Rebuild of only the subtree below decision node `node` of `from`, as a tree of its own
// (BeliefTree::BuildBelow) of `scenario_below` (ScenarioBelow), with the orders of `orders`
// whose keys extend the node's: its decision nodes come in the order ScopeOf gives the same
// subtree in Rebuild's tree, with the same waypoints. A trial of the finish-order search costs
// its subtree's size, not the tree's.
PolicyTree RebuildBelow(const Scenario& scenario_below, const Planner::Options& options,
                        const PolicyTree& from, const OrdersByKey& orders, int node);

// Alternates "fix the discrete choices, optimise the waypoints, re-derive the choices" on a
// fixed tree until the expected reward stops increasing. `held`, when given, is the time-0
// assignment held wherever several robots survive to the end in the first round. Only the
// waypoints in `scope` move. Returns the expected reward of the (drivable) result counted over
// the scope: the whole expected reward when the scope is the whole tree. `held_outcomes`, when
// given, narrows where `held` applies (indices into tree.outcome_nodes(), within the scope).
// `search_lone` runs the bounded search over lone-survivor choices in every round.
double Alternate(const Scenario& scenario, const Planner::Options& options,
                 const std::vector<int>* held, const BeliefTree& tree, Policy* policy,
                 SolveStats* stats, int* rounds, bool* converged, const Scope& scope,
                 bool search_lone = false, const std::vector<int>* held_outcomes = nullptr);

}  // namespace hedge::internal

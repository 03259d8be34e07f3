// The discrete searches around alternation: re-planning subtrees from fresh starts, finish
// orders, and the coarse-to-fine starts of two robots with many checkpoints.
#pragma once

#include <vector>

#include "hedge/planner.h"
#include "hedge/policy.h"
#include "hedge/scenario.h"
#include "planner/progress.h"
#include "planner/surrogate.h"

namespace hedge::internal {

// Re-plans one subtree at a time from fresh starts: for every decision node (below the root)
// and each of its best few assignments of the alive robots, every robot in the subtree heads
// straight for its destination, the subtree alone is alternated (where the robots are at its
// root stays fixed), and the result is kept if the whole plan improves. This finds discrete
// choices deep in the tree that alternating from the root's starts does not reach.
// `progress` (may be null) hears of each pass as a stage and of each node as a step.
double SearchSubtrees(const Scenario& scenario, const Planner::Options& options, PolicyTree* pt,
                      double value, SolveStats* stats, int* rounds, ProgressReporter* progress);

// The discrete choices of the root's first-level subtrees jointly with the root's waypoints:
// for each first-level decision node (or, with one checkpoint, final outcome) and each of its
// best few assignments, the subtree heads straight for it, its final outcomes hold it in the
// first round, and the whole tree is alternated (the root's waypoints move with it, which
// re-planning the subtree alone cannot do). Keeps the best restart if it improves the plan; returns
// the plan's value. Skipped when restarts x decision nodes exceed 2,000 (its cost would then
// dominate the plan).
double SearchFirstLevelJointly(const Scenario& scenario, const Planner::Options& options,
                               PolicyTree* pt, double value, SolveStats* stats, int* rounds);

// Local search over finish orders: toggles one robot's order at one decision node (finish at a
// reachable open destination, another one, or not at all), re-optimises that node's subtree
// with the waypoints above held, keeps improvements, and alternates the whole tree at the end.
double SearchFinishOrders(const Scenario& scenario, const Planner::Options& options, PolicyTree* pt,
                          double value, SolveStats* stats, int* rounds);

// Two robots with many checkpoints: the plans for every other checkpoint (recursively), the
// best few with distinct discrete choices, give the starts, their both-alive paths followed at
// the same pace (so within reach).
std::vector<PolicyTree> CoarseToFineStarts(const Planner::Options& options,
                                           const Scenario& scenario, const StopCondition& stop);

}  // namespace hedge::internal

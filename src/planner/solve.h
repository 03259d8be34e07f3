// The planner's top level, shared by Planner::Solve and the coarse-to-fine starts (which plan
// the same scenario with every other checkpoint first).
#pragma once

#include <vector>

#include "hedge/planner.h"
#include "hedge/policy.h"
#include "hedge/scenario.h"
#include "planner/progress.h"
#include "planner/surrogate.h"

namespace hedge::internal {

// Two robots with more checkpoints than this start from coarser plans only (see SolvePlan),
// from at most kMaxChains of them (the best distinct ones): each costs an alternation over
// the whole finer tree.
constexpr int kStraightStartsUpTo = 64;
constexpr int kMaxChains = 4;

// Solve's body. `chains`, when given, receives the best plan of every distinct set of
// discrete choices the starts reached, best first: a finer level starts from each of them.
// `progress` may be null (the coarse levels report as one stage of the finest).
Planner::Plan SolvePlan(const Planner::Options& options, const Scenario& scenario,
                        Clock::time_point start_time, const StopCondition& stop,
                        std::vector<PolicyTree>* chains, ProgressReporter* progress);

}  // namespace hedge::internal

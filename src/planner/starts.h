// Where the searches start: candidate assignments of robots to destinations, best straight-line
// value first, and the facts about a scenario that decide which searches run.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "hedge/belief_tree.h"
#include "hedge/policy.h"
#include "hedge/scenario.h"

namespace hedge::internal {

// Injective maps CandidateAssignments enumerates at most (in depth-first order).
constexpr std::size_t kMaxEnumeratedAssignments = 5040;

// Candidate time-0 assignments (robot -> destination, -1 for none), best straight-line value
// first: the best max_count of the first kMaxEnumeratedAssignments injective maps.
std::vector<std::vector<int>> CandidateAssignments(const Scenario& scenario, RobotSet robots,
                                                   const std::vector<Eigen::Vector2d>& positions,
                                                   DestinationSet open, int max_count);

// How many assignments CandidateAssignments returns for `robots` robots and `open` open
// destinations, without making them: what a search checks its budget with first.
std::int64_t CountCandidateAssignments(int robots, int open, int max_count);

// Whether any robot could reach any destination by the last checkpoint: only then can finish
// orders before it matter.
bool CanFinishEarly(const Scenario& scenario);

// Whether any robot could reach any destination strictly before the last checkpoint. If not, a
// finish order can only complete at tau_k, where the final assignment, with tau_k's news, does
// at least as well (docs/model.md): finish orders cannot raise the plan.
bool CanFinishBeforeLast(const Scenario& scenario);

// Every discrete choice of a plan (who goes where at each outcome): two plans that agree on
// them took the same branch of the search.
std::vector<int> ChoicesOf(const Scenario& scenario, const BeliefTree& tree, const Policy& policy);

}  // namespace hedge::internal

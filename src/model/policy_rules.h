// Rule-built policies on a tree built once: the planner's starts (one straight policy per
// candidate assignment, and the reactive one) are all on the same belief tree when nobody can
// finish early, and building that tree for each of them cost more than the policies.
#pragma once

#include <vector>

#include "hedge/policy.h"
#include "hedge/scenario.h"

namespace hedge::internal {

// The policy BuildPolicy(scenario, options, rule) builds, on `tree`, a tree built without a
// finish rule: true when the rule sends nobody to finish, for then BuildPolicy would build this
// very tree; false at the rule's first finish order (*policy is then unspecified). Throws like
// BuildPolicy for a move out of reach.
bool PolicyOnTree(const Scenario& scenario, const BeliefTree& tree, const MoveRule& rule,
                  Policy* policy);

// BuildPolicy on the subtree below knowledge state `state` (BeliefTree::BuildBelow), for a
// scenario whose robots start where they are at the state: its root's positions are the
// robots' starts, as everything that reads a policy takes them.
PolicyTree BuildPolicyBelow(const Scenario& scenario, const BeliefTree::Options& options,
                            const BeliefNode& state, const MoveRule& rule);

// StraightPolicy's rule: each alive robot heads straight for target[robot] (HeadFor).
MoveRule StraightRule(const Scenario& scenario, std::vector<int> target);

// ReactivePolicy's rule at decision nodes (its leaves' routes are not part of it): the alive
// robots head for the assignment that is best if nobody fails from here on.
MoveRule ReactiveRule(const Scenario& scenario);

}  // namespace hedge::internal

// Baseline policies to measure a plan against (what hedging is worth), expressed as policies
// on a belief tree so that both Evaluate and the Simulator score them.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "hedge/belief_tree.h"
#include "hedge/policy.h"
#include "hedge/scenario.h"

namespace hedge {

enum class BaselineKind {
  // At time 0 and at every checkpoint the alive robots take the optimal assignment from where
  // they stand as if nobody will fail, and drive straight toward it (replan on news).
  kReactive,
  // The optimal assignment from the starts, never revised: each robot heads for its initial
  // destination; a lone survivor goes to its best destination (MODEL.md's lone-survivor rule),
  // and at the final assignment robots without an initial destination share what is left
  // (MODEL.md: every robot that can complete a task completes one).
  kFixed,
  // One named robot always heads for one named destination (the thesis' "always heads toward
  // d1 / d2"); the others act as kReactive with that destination taken while it is alive.
  kStraight,
};
std::string_view ToString(BaselineKind kind);
// Inverse of ToString; throws std::invalid_argument naming the text.
BaselineKind ParseBaselineKind(std::string_view text);

struct Baseline {
  BaselineKind kind = BaselineKind::kReactive;
  // kStraight only: indices into the scenario's robots and destinations.
  int robot = -1;
  int destination = -1;
};

// What ParseBaseline accepts, for help texts.
inline constexpr std::string_view kBaselineSyntax = "reactive, fixed or straight:ROBOT=DESTINATION";

// "reactive", "fixed" or "straight:ROBOT=DESTINATION" with the scenario's names.
std::string BaselineName(const Scenario& scenario, const Baseline& baseline);
// Inverse of BaselineName. Throws std::invalid_argument naming what is wrong ("no robot named
// 'r9'", "unknown policy 'foo'").
Baseline ParseBaseline(const Scenario& scenario, std::string_view text);

// The baselines worth comparing: reactive, fixed, and straight for every robot and destination
// when there are at most max_straight_pairs such pairs.
std::vector<Baseline> StandardBaselines(const Scenario& scenario, int max_straight_pairs = 6);

// Each returns the policy with the tree it shapes (robots finish on arrival, so finish orders
// are part of it) and explicit leaf routes. Throw like BuildPolicy, and std::invalid_argument
// for a straight robot or destination out of range.
PolicyTree ReactivePolicy(const Scenario& scenario, const BeliefTree::Options& options = {});
PolicyTree FixedPolicy(const Scenario& scenario, const BeliefTree::Options& options = {});
PolicyTree StraightTowardPolicy(const Scenario& scenario, int robot, int destination,
                                const BeliefTree::Options& options = {});
PolicyTree BuildBaseline(const Scenario& scenario, const Baseline& baseline,
                         const BeliefTree::Options& options = {});

}  // namespace hedge

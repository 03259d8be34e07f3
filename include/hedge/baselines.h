// Baseline policies to measure a plan against (what hedging is worth), expressed as policies
// on a belief tree so that both Evaluate and the Simulator score them.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "hedge/belief_tree.h"
#include "hedge/policy.h"
#include "hedge/scenario.h"
#include "hedge/stop_condition.h"

namespace hedge {

enum class BaselineKind {
  // At time 0 and at every checkpoint the alive robots take the optimal assignment from where
  // they stand as if nobody will fail, and drive straight toward it (replan on news).
  kReactive,
  // The optimal assignment from the starts, never revised: each robot heads for its initial
  // destination; a lone survivor goes to its best destination (docs/model.md's lone-survivor
  // rule), and at the final assignment robots without an initial destination share what is left
  // (docs/model.md: every robot that can complete a task completes one).
  kFixed,
  // The thesis' comparison (3.1, "the robot always heads in the direction of d1 or d2", free to
  // change destination at checkpoints): at every decision node where the named robot is alive,
  // its waypoint is the point of its reach disc nearest the named destination; every other
  // robot's waypoints are optimised given those; the leaves follow docs/model.md's rules, for
  // the named robot too. Nobody is sent to finish before the last checkpoint.
  kToward,
  // One named robot drives straight to one named destination and completes it whatever it
  // learns; the others act as kReactive with that destination taken while it is alive.
  kCommitted,
};
std::string_view ToString(BaselineKind kind);
// Inverse of ToString; throws std::invalid_argument naming the text.
BaselineKind ParseBaselineKind(std::string_view text);

struct Baseline {
  BaselineKind kind = BaselineKind::kReactive;
  // kToward and kCommitted: indices into the scenario's robots and destinations.
  int robot = -1;
  int destination = -1;
  // Set by ParseBaseline when the text used a deprecated spelling: what to write instead, for
  // the caller to pass on (the library prints nothing).
  std::string deprecation = {};
};

// What ParseBaseline accepts, for help texts.
inline constexpr std::string_view kBaselineSyntax =
    "reactive, fixed, toward:ROBOT=DESTINATION or committed:ROBOT=DESTINATION";

// "reactive", "fixed", "toward:ROBOT=DESTINATION" or "committed:ROBOT=DESTINATION" with the
// scenario's names.
std::string BaselineName(const Scenario& scenario, const Baseline& baseline);
// Inverse of BaselineName (also accepting "straight:ROBOT=DESTINATION", the old name of
// committed, with a deprecation note). Throws std::invalid_argument with a complete message
// ("no robot named 'r9'", "unknown policy 'foo' (expected ...)").
Baseline ParseBaseline(const Scenario& scenario, std::string_view text);

// The baselines worth comparing: reactive, fixed, and toward and committed for every robot and
// destination when there are at most max_pairs such pairs.
std::vector<Baseline> StandardBaselines(const Scenario& scenario, int max_pairs = 6);

// Each returns the policy with the tree it shapes (robots finish on arrival, so finish orders
// are part of it). Throw like BuildPolicy, and std::invalid_argument for a robot or
// destination out of range. `stop` is checked at every decision node and every 64 leaves (one
// assignment each: a tree of 10^5 nodes takes tenths of a second); past it they throw
// StoppedError, since a rule applied to part of the tree is no baseline.
PolicyTree ReactivePolicy(const Scenario& scenario, const BeliefTree::Options& options = {},
                          const StopCondition& stop = {});
PolicyTree FixedPolicy(const Scenario& scenario, const BeliefTree::Options& options = {},
                       const StopCondition& stop = {});
PolicyTree CommittedPolicy(const Scenario& scenario, int robot, int destination,
                           const BeliefTree::Options& options = {}, const StopCondition& stop = {});

struct TowardOptions {
  // Iterations of each L-BFGS solve of the other robots' waypoints; raise for deep trees.
  int max_iterations = 500;
  // At most this many combinations of straight-line starts (each other robot heading for a
  // destination); beyond it, only "every other robot heads for d" for each d.
  int max_starts = 16;
  // When set and shaped like the toward tree (e.g. the planner's plan without early finishes),
  // its waypoints of the other robots are one more start.
  const PolicyTree* extra_start = nullptr;
  // Checked at every evaluation of the objective (one tree evaluation) and between the solves:
  // a stop ends the optimisation at once, and the best policy found so far is returned.
  StopCondition stop;

  bool IsValid(std::string* why) const;
};

// How the toward optimisation ended (TowardSummary::termination).
enum class TowardTermination {
  kCompleted,  // every start's solve ran to its end (converged or TowardOptions::max_iterations)
  kTimeLimit,  // the stop condition's deadline stopped it; the policy is the best found so far
  kCancelled,  // the stop condition's token was cancelled; the policy is the best found so far
};
// "completed", "time_limit", "cancelled" (printed only, so no parser).
std::string_view ToString(TowardTermination termination);

struct TowardSummary {
  TowardTermination termination = TowardTermination::kCompleted;
  int num_starts = 0;                // starting points, each valued once
  int num_solves = 0;                // L-BFGS solves begun (a stopped one included)
  std::int64_t num_evaluations = 0;  // the solves' objective evaluations (one tree pass each)
  double expected_reward = 0.0;      // of the returned policy
  double seconds = 0.0;
};

// `summary`, when given, says how the optimisation ended and what it cost.
PolicyTree TowardPolicy(const Scenario& scenario, int robot, int destination,
                        const BeliefTree::Options& options = {}, const TowardOptions& toward = {},
                        TowardSummary* summary = nullptr);

// `plan`, when given, is an extra start for kToward (TowardOptions::extra_start); `stop` is
// kToward's TowardOptions::stop (its best policy so far when stopped) and the others' `stop`
// (StoppedError when stopped).
PolicyTree BuildBaseline(const Scenario& scenario, const Baseline& baseline,
                         const BeliefTree::Options& options = {}, const PolicyTree* plan = nullptr,
                         const StopCondition& stop = {});

}  // namespace hedge

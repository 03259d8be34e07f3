// Planner: chooses every waypoint of the belief tree to maximise the expected reward.
#pragma once

#include <cmath>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>

#include "hedge/belief_tree.h"
#include "hedge/bound.h"
#include "hedge/evaluate.h"
#include "hedge/policy.h"
#include "hedge/scenario.h"
#include "hedge/stop_condition.h"

namespace hedge {

// How a plan's search ended (Plan::Summary::termination).
enum class PlanTermination {
  kConverged,          // every start reached a fixed point of its discrete choices
  kNoConvergence,      // some start hit Options::max_alternations; the plan is the best found
  kNothingToOptimise,  // no decision node (one robot, or no checkpoint): the plan is closed-form
  kTimeLimit,          // Options::max_seconds or the stop condition's deadline stopped the
                       // search; the plan is the best found so far
  kCancelled,          // the stop condition's token was cancelled; the plan is the best found
                       // so far
};
std::string_view ToString(PlanTermination type);
// Inverse of ToString; throws std::invalid_argument naming the text.
PlanTermination ParsePlanTermination(std::string_view text);
// The termination of a search its stop condition ended for `reason`: kTimeLimit for a deadline,
// kCancelled for a token, `otherwise` when it did not stop.
PlanTermination PlanTerminationOf(StopCondition::Reason reason, PlanTermination otherwise);
// The names before each long-running call had its own termination enum; kept for one release.
using TerminationType [[deprecated("use PlanTermination")]] = PlanTermination;
[[deprecated("use ParsePlanTermination")]] PlanTermination ParseTerminationType(
    std::string_view text);

// What Planner::Estimate expects a solve to cost, before building the tree.
struct SolveEstimate {
  // The belief tree's size (EstimateTreeSize; finish orders do not change it).
  TreeSize tree;
  // Expected solve seconds on the calibration machine (docs/benchmarks.md, "Time estimate"):
  // work x fitted seconds per unit. Within a factor of 2 on the calibration set of larger teams;
  // two robots spread more (90% within 2.6, the worst 15 times: their finish-order searches).
  // A guide for choosing a method or a limit, not a promise. 0 when there is no decision node.
  double seconds = 0.0;
  // What it is based on: the model's work units (nodes^a x robots^b, fitted exponents) and the
  // fitted seconds per unit.
  double work = 0.0;
  double seconds_per_unit = 0.0;
  // False when the tree exceeds Options::tree's limits (Solve would throw std::length_error).
  bool within_limits = true;
  // One line: the inputs and the model ("12 robots, 1 checkpoint, 8,193 nodes: ...").
  std::string basis;
};

class Planner {
 public:
  struct Options {
    BeliefTree::Options tree;
    // Per robot, the lone-survivor destination choices are tried exhaustively in every start
    // when there are at most this many combinations (m^L for L lone outcomes, m destinations);
    // beyond, they come from alternation and the bounded search below. The cost is m^L
    // continuous solves per robot and round: 4096 is the old exhaustive search (a test oracle).
    std::int64_t max_enumerated_choices = 16;
    // Once, on the best start's plan, each robot's lone-survivor choices are searched with
    // bounded cost (runs of one destination, then single changes: about L m^2 + 2 L m solves)
    // when it has at most this many lone outcomes; 0 turns it off.
    int max_lone_search_outcomes = 16;
    // Starting assignments (robot -> destination at time 0) tried, best straight-line value
    // first; raise it to search harder for many robots.
    int max_starts = 24;
    // With three or more robots, two or more checkpoints and more starts than this, each start
    // is first ranked by one alternation round, and only the best this many with distinct
    // discrete choices are alternated to the end (the others keep their first round); 0
    // alternates every start to the end. Most of the starts' cost was in starts that end far
    // below the best; what it gives up is measured in docs/benchmarks.md ("Screened starts").
    int max_refined_starts = 8;
    // Rounds of "fix the discrete choices, optimise the waypoints, re-derive the choices" per
    // start; each round can only increase the expected reward.
    int max_alternations = 50;
    // Sweeps of the local search over finish orders (who finishes where before the last
    // checkpoint) over every decision node; it ends after a sweep that keeps no change. Only
    // run when some robot can reach a destination by then.
    int max_finish_passes = 20;
    // The finish-order search runs from the best this many starts with distinct discrete
    // choices (after their alternation); 0 turns it off.
    int max_finish_search_starts = 3;
    // Passes of the subtree search (re-plan one knowledge state's subtree from fresh starts,
    // keep improvements), and the assignments tried per subtree, best straight-line value
    // first. 0 passes plans from the root's starts only. The passes also end once one gains
    // less than 1e-6 of the plan's value (each pass gains less than the one before).
    int max_subtree_passes = 3;
    int max_subtree_starts = 4;
    // The subtree search runs only on trees with at most this many decision nodes: it costs
    // several times the rest of the plan (each node's subtree is re-planned), and about the
    // tree's size times its depth.
    int max_subtree_search_nodes = 4000;
    // Two robots with more checkpoints than this also start from the plan for every other
    // checkpoint (recursively), since their choices cannot be enumerated any more.
    int coarse_to_fine_checkpoints = 4;
    // Wall-clock budget: past it the search stops (inside every loop and every L-BFGS run) and
    // returns the best plan found (still drivable, its expected reward still exact), with
    // termination kTimeLimit. 0 = no limit.
    // (`max_solve_seconds` is the deprecated spelling, kept for one release: the same storage.)
    union {
      double max_seconds = 60.0;
      [[deprecated("use max_seconds")]] double max_solve_seconds;
    };
    // Threads for independent starts and subtree restarts (0 = every hardware thread); the
    // plan does not depend on it.
    int num_threads = 2;
    // L-BFGS iterations per continuous solve.
    int max_lbfgs_iterations = 500;
    // Relative change in expected reward at which a continuous solve stops. Tight: an
    // independent SLSQP solve (bench/scipy_reference.py) ends within 1e-11 of these plans,
    // and at 1e-12 two-robot plans stopped up to 1e-10 short of it.
    double function_tolerance = 1e-14;
    double gradient_tolerance = 1e-10;
    // Solve each continuous problem by a primal-dual interior-point method first, and by
    // L-BFGS only where it does not finish (docs/planner.md, "The continuous solve"). It
    // converges where L-BFGS creeps (a waypoint whose best place is a destination) and where
    // L-BFGS stops short on a rim. Unset (the default) means for teams of three or more in
    // which some robot can finish before the last checkpoint, where those kinks arise: on 80
    // such random missions of 3-6 robots plans took 12x less CPU than before (2.6x less than
    // with L-BFGS alone), 17 higher and 2 lower (docs/benchmarks.md). Elsewhere L-BFGS from
    // its warm starts converges in a few iterations and the interior-point method, starting
    // afresh, was slower for the same plans (two robots, k = 1,024: 12 -> 95 ms; ManyRobots
    // 5 x 5, nobody early: 2.8 -> 6.8 CPU s). true or false forces it; the plan's
    // summary.options says which was used.
    std::optional<bool> interior_point;

    // False (with the reason in *why) if some option is out of range.
    bool IsValid(std::string* why) const;
  };

  struct Summary {
    PlanTermination termination = PlanTermination::kNothingToOptimise;
    std::string message;
    // "exact" (this planner) or "approximate" (hedge/approximate.h's ApproximatePlan).
    std::string method = "exact";
    int num_decision_nodes = 0;
    int num_waypoints = 0;
    int num_starts = 0;
    int num_alternations = 0;
    int num_continuous_solves = 0;
    // Continuous solves that stopped before converging (max_lbfgs_iterations, a failed line
    // search): their waypoints are drivable but may be short of the fixed choices' optimum.
    int num_unconverged_solves = 0;
    // Total iterations over every continuous solve: L-BFGS's, and with
    // Options::interior_point the interior-point method's too.
    int iterations = 0;
    double expected_reward = 0.0;
    double tree_seconds = 0.0;
    double solve_seconds = 0.0;
    double total_seconds = 0.0;
    // The options the plan was made with.
    Options options;

    std::string BriefReport() const;
    std::string FullReport() const;
  };

  // What Solve reports while it works, for progress bars: the stage, how far into it, and the
  // best expected reward found so far.
  struct Progress {
    // "starts", "coarse levels", "finish orders", "lone survivors", "first-level subtrees"
    // or "subtrees" (once per pass, a step per decision node).
    std::string_view stage;
    int done = 0;
    int total = 0;                            // 0 when not known in advance
    double best_expected_reward = -INFINITY;  // of the steps done so far
  };
  // Called from the solving threads, one call at a time; keep it short.
  using ProgressCallback = std::function<void(const Progress&)>;

  Planner() = default;
  explicit Planner(Options options);
  const Options& options() const { return options_; }

  struct Plan;
  // Throws ScenarioError for an invalid scenario and std::length_error when the tree exceeds
  // options.tree.max_decision_nodes. `stop` ends the search early, with max_seconds
  // (whichever comes first): every loop checks it, down to each L-BFGS iteration, and the plan
  // is then the best drivable one found so far (termination kTimeLimit, or kCancelled when
  // the token was cancelled, from any thread). Building the tree is not interrupted.
  // `progress`, when set, hears of every start and search step as it ends.
  Plan Solve(const Scenario& scenario, const StopCondition& stop = {},
             const ProgressCallback& progress = {}) const;

  // The tree's size and the expected solve time, from a cost model calibrated on measured
  // solves (docs/benchmarks.md); cheap (no tree is built). Throws ScenarioError for an invalid
  // scenario.
  SolveEstimate Estimate(const Scenario& scenario) const;

 private:
  Options options_;
};

struct Planner::Plan {
  Scenario scenario;
  BeliefTree tree;
  Policy policy;
  Evaluation evaluation;
  Planner::Summary summary;
  // An upper bound on every policy's expected reward (hedge/bound.h), when the caller computed
  // one (`hedge plan` does); written to and read from the plan JSON as "bound".
  std::optional<Bound> bound;

  // True when the search ran to its end (kConverged or kNothingToOptimise). Every plan is
  // drivable and its expected reward exact; after kNoConvergence or kTimeLimit it is the best
  // found so far, and more time or alternations may improve it.
  bool is_success() const {
    return summary.termination == PlanTermination::kConverged ||
           summary.termination == PlanTermination::kNothingToOptimise;
  }
};
using Plan = Planner::Plan;

}  // namespace hedge

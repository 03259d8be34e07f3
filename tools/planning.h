// How every command that plans (plan, simulate, compare, render, sweep) plans: the limit
// options they share with `hedge plan`, the refusal of a tree estimated far past the limit,
// Ctrl-C's token, the progress bar, and the one stderr line of an optimisation that stopped
// early (docs/cli.md, `--max-seconds`). One place, so that a limit means the same in each.
// (`next` and `schedule` have limits of their own: a decision's, and the schedule search's.)
#pragma once

#include <string>
#include <string_view>

#include <CLI/CLI.hpp>

#include "hedge/baselines.h"
#include "hedge/planner.h"
#include "hedge/stop_condition.h"

namespace hedge::cli {

// Adds --max-starts, --max-seconds (default options.max_seconds; 0: no limit) and
// --interior-point to `options`:
// one definition for the commands above. `limit_help` says what the limit stops and what the
// command then prints.
void AddPlanningOptions(CLI::App* command, Planner::Options& options, std::string_view limit_help);

// A tree whose estimated solve time is more than this many times the limit is refused up
// front: the search would stop long before its end, with a plan little better than its first
// start. The estimate is within a factor of 2 on its calibration set of teams and 15 on two
// robots'; 50 leaves room for it.
constexpr double kFarPastLimit = 50.0;

// "2.5 s" below 10 s, "193 s" above.
std::string SecondsText(double seconds);

// The advice after "raise --max-seconds, plan fewer robots or checkpoints" for a command with
// --method; commands without one (render, sweep) pass "".
constexpr std::string_view kOrApproximate = ", or use --method approximate";

// Throws std::runtime_error (exit 1), naming the estimate, the limit and the options that
// would help (`also` appended), when `plans` exact plans of this estimate are more than
// kFarPastLimit times `limit` (0: no limit).
void RefuseFarPastLimit(const SolveEstimate& estimate, double limit, int plans = 1,
                        std::string_view also = kOrApproximate);

// The exact plan within options.max_seconds and Ctrl-C: refused up front when far past the
// limit (RefuseFarPastLimit's `also`), with a bar on a terminal. The caller prints ReportStop's
// line where it fits (hedge plan: after the plan, so that it is not scrolled away).
Plan PlanExactly(const Scenario& scenario, const Planner::Options& options,
                 std::string_view also = kOrApproximate);

// The approximate method's plan on the whole tree within the same limit and Ctrl-C (the
// decision nodes not reached follow the reactive rule).
Plan PlanApproximately(const Scenario& scenario, const Planner::Options& options);

// The one stderr line of a plan that did not run to its end: the plan is still used, and the
// exit status stays 0 (130 after Ctrl-C). Nothing otherwise.
void ReportStop(const Plan& plan);

// The upper bound's stop after a plan: its own 0.5 s budget under a limit, so that the command
// stays within the limit plus a little (stopped early the bound is still valid, only looser),
// and Ctrl-C. Made when the bound starts (made before the plan, the plan would spend it).
StopCondition BoundStop(const Planner::Options& options);

// BuildBaseline within `seconds` (0: no limit) and Ctrl-C for a toward baseline (an
// optimisation of the other robots; stopped, the best policy found so far, said in one stderr
// line); the rule-based baselines take tenths of a second at most and have no part worth
// printing.
PolicyTree BuildBaselineWithinLimit(const Scenario& scenario, const Baseline& baseline,
                                    double seconds, const PolicyTree* plan);

}  // namespace hedge::cli

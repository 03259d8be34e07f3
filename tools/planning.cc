// How every command that plans plans (tools/planning.h).
#include "planning.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include <fmt/format.h>

#include "cli_common.h"
#include "hedge/approximate.h"
#include "interrupt.h"
#include "progress_bar.h"

namespace hedge::cli {

void AddPlanningOptions(CLI::App* command, Planner::Options& options, std::string_view limit_help) {
  command->add_option("--max-starts", options.max_starts, "starting assignments to try per plan")
      ->capture_default_str()
      ->transform(WholeNumber())
      ->check(CLI::PositiveNumber);
  command->add_option("--max-seconds", options.max_seconds, std::string(limit_help))
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  // Unset unless given: the planner then decides (on for teams that can finish early).
  CLI::Option* on = command->add_flag_callback(
      "--interior-point", [&options] { options.interior_point = true; },
      "solve each continuous problem by the interior-point method first, L-BFGS where it does "
      "not finish (the default for teams that can finish early; docs/cli.md)");
  command
      ->add_flag_callback(
          "--no-interior-point", [&options] { options.interior_point = false; },
          "L-BFGS only (the default elsewhere)")
      ->excludes(on);
}

std::string SecondsText(double seconds) {
  return seconds < 10 ? fmt::format("{:.2g} s", seconds) : fmt::format("{:.0f} s", seconds);
}

void RefuseFarPastLimit(const SolveEstimate& estimate, double limit, int plans,
                        std::string_view also) {
  // A sweep's plans each stop at the planner's default limit, so none counts for more; a single
  // plan's own limit is `limit` itself.
  const double each =
      plans == 1 ? estimate.seconds : std::min(estimate.seconds, Planner::Options{}.max_seconds);
  const double seconds = plans * each;
  if (!(limit > 0 && estimate.within_limits && seconds > kFarPastLimit * limit)) return;
  const std::string what =
      plans == 1
          ? fmt::format("the exact planner's estimated solve time, {},", SecondsText(seconds))
          : fmt::format("the estimated time of {} exact plans, {} ({} each),", plans,
                        SecondsText(seconds), SecondsText(each));
  throw std::runtime_error(
      fmt::format("{} is far past --max-seconds {:g} ({}): raise --max-seconds (0: no limit), "
                  "plan fewer robots or checkpoints{}",
                  what, limit, estimate.basis, also));
}

Plan PlanExactly(const Scenario& scenario, const Planner::Options& options, std::string_view also) {
  const Planner planner(options);
  RefuseFarPastLimit(planner.Estimate(scenario), options.max_seconds, 1, also);
  Plan plan;
  {
    // The planner says which stage it is in and how far; the bar shows it with the best value
    // so far and the time against the limit (gone before the stop line is printed).
    ProgressBar bar("planning", "");
    Planner::ProgressCallback report;
    if (bar.enabled()) {
      report = [&bar, budget = options.max_seconds](const Planner::Progress& p) {
        const std::string steps = p.total > 0 ? fmt::format(" {}/{}", p.done, p.total) : "";
        const std::string best = std::isfinite(p.best_expected_reward)
                                     ? fmt::format(", best {:.6f}", p.best_expected_reward)
                                     : "";
        const std::string limit = budget > 0 ? fmt::format(" of at most {:g} s", budget) : "";
        bar.Draw(
            p.total > 0 ? static_cast<double>(p.done) / p.total : 0.0,
            fmt::format("{}{}{}, {:.1f} s{}", p.stage, steps, best, bar.ElapsedSeconds(), limit),
            p.stage);
      };
    }
    // Ctrl-C cancels the search: the best plan so far is used and the status is 130.
    plan = planner.Solve(scenario, InterruptStop(), report);
  }
  return plan;
}

Plan PlanApproximately(const Scenario& scenario, const Planner::Options& options) {
  const StopCondition stop = InterruptStop(options.max_seconds);
  Plan plan = ApproximatePlan(scenario, {}, options.tree, stop);
  // The limit the plan ran under, for the stop line (the groups' plans have none of their own).
  plan.summary.options.max_seconds = options.max_seconds;
  return plan;
}

void ReportStop(const Plan& plan) {
  const Planner::Summary& summary = plan.summary;
  if (summary.termination == PlanTermination::kTimeLimit) {
    fmt::print(
        stderr,
        "hedge: stopped at the {:g} s limit after {:.2f} s; the plan is the best found so far\n",
        summary.options.max_seconds, summary.total_seconds);
  } else if (summary.termination == PlanTermination::kCancelled) {
    fmt::print(stderr, "hedge: interrupted after {:.2f} s; the plan is the best found so far\n",
               summary.total_seconds);
  }
}

StopCondition BoundStop(const Planner::Options& options) {
  return InterruptStop(options.max_seconds > 0 ? 0.5 : 0.0);
}

PolicyTree BuildBaselineWithinLimit(const Scenario& scenario, const Baseline& baseline,
                                    double seconds, const PolicyTree* plan) {
  if (baseline.kind != BaselineKind::kToward) return BuildBaseline(scenario, baseline, {}, plan);
  TowardOptions toward;
  toward.extra_start = plan;
  toward.stop = InterruptStop(seconds);
  TowardSummary summary;
  PolicyTree built =
      TowardPolicy(scenario, baseline.robot, baseline.destination, {}, toward, &summary);
  // Stopped before or during it, the optimisation kept what it had (its summary says which).
  if (summary.termination == TowardTermination::kCancelled) {
    fmt::print(stderr, "hedge: interrupted after {:.2f} s of {}; it is the best found so far\n",
               summary.seconds, BaselineName(scenario, baseline));
  } else if (summary.termination == TowardTermination::kTimeLimit) {
    fmt::print(stderr,
               "hedge: stopped at the {:g} s limit after {:.2f} s of {}; it is the best found so "
               "far\n",
               seconds, summary.seconds, BaselineName(scenario, baseline));
  }
  return built;
}

}  // namespace hedge::cli

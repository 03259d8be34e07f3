// hedge::internal pieces of the checkpoint-schedule search (src/analysis/schedule.cc): the
// cached, budgeted value of E*, the constraint projection, and the envelope-theorem gradient.
#pragma once

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <vector>

#include "hedge/planner.h"
#include "hedge/schedule.h"
#include "hedge/stop_condition.h"

namespace hedge::internal {

// The free checkpoints tau_1 < ... < tau_{K-1} of a schedule (H is implicit).
using FreeTimes = std::vector<double>;

// Where the free checkpoints of a K-checkpoint schedule may lie: tau_1 >= gap,
// tau_{j+1} - tau_j >= gap, H - tau_{K-1} >= gap.
struct ScheduleBox {
  double horizon = 0.0;
  // The effective gap: Options::min_gap, but never below a small fraction of H (checkpoints
  // must stay strictly increasing).
  double gap = 0.0;
  int free = 0;  // K - 1

  double Lower(int i) const { return gap * (i + 1); }
  double Upper(int i) const { return horizon - gap * (free - i); }
  // The nearest allowed schedule (Euclidean projection: bounded isotonic regression of the
  // gap-shifted times).
  FreeTimes Project(const FreeTimes& times) const;
  bool Allows(const FreeTimes& times) const;
};

// E*(tau) by planner solves, cached by schedule, counting solves and honouring the stop
// condition and the evaluation budget. Thread-safe.
class ScheduleEvaluator {
 public:
  ScheduleEvaluator(const Scenario& scenario, double horizon,
                    const ScheduleOptimizer::Options& options, const StopCondition& stop);

  struct Evaluated {
    double value = 0.0;
    std::shared_ptr<const Plan> plan;  // only when asked for
  };
  // E* of `times` + H; nullopt once stopped or out of budget. `force` solves even then (the
  // result must have one plan).
  std::optional<Evaluated> Solve(const FreeTimes& times, bool want_plan, bool force = false);
  // The plan of `times`: the one kept from its solve when it is the best schedule solved so
  // far (after a stop a new solve would be cut short), else a new (forced) solve.
  std::shared_ptr<const Plan> PlanOf(const FreeTimes& times);
  // Several at once on Options::num_threads threads (values only); nullopt where not solved.
  std::vector<std::optional<double>> SolveAll(const std::vector<FreeTimes>& schedules);

  // Why the search must stop, if it must (time, cancellation, budget).
  std::optional<ScheduleTermination> StopReason() const;
  std::int64_t evaluations() const { return evaluations_.load(); }
  std::vector<double> Checkpoints(const FreeTimes& times) const;
  const StopCondition& stop() const { return stop_; }
  void SetPlannedWork(std::int64_t work) { planned_work_ = work; }

 private:
  Plan SolveWithPlanner(const FreeTimes& times, int threads) const;
  // Keeps `plan` if it is the best solved so far (ties: the first).
  void Keep(const FreeTimes& times, std::shared_ptr<const Plan> plan);
  // Counts one solve, or false once stopped or out of budget.
  bool TryReserve();
  void Report();

  const Scenario& scenario_;
  double horizon_;
  const ScheduleOptimizer::Options& options_;
  StopCondition stop_;
  int threads_;
  std::atomic<std::int64_t> evaluations_{0};
  std::atomic<bool> budget_spent_{false};
  std::atomic<std::int64_t> planned_work_{0};
  std::mutex mutex_;
  std::map<FreeTimes, double> cache_;
  FreeTimes best_times_;
  std::shared_ptr<const Plan> best_plan_;
};

// d E / d tau_j for the free checkpoints at the plan's optimal waypoints with their scaled
// offsets s = (w - p) / R held fixed (the envelope theorem: the disc map scales with the
// reach), by central differences of hedge::Evaluate with waypoints re-built top-down.
// One-sided where a finish order would fall out of reach on one side, 0 where on both.
// *evaluations counts the Evaluate calls.
std::vector<double> ScheduleGradient(const Plan& plan, const ScheduleBox& box, double step,
                                     std::int64_t* evaluations);

// The expected reward of `plan`'s waypoints (as scaled offsets) moved to the checkpoints
// `times` + H, or nullopt when some finish order falls out of reach. Exposed for the tests.
std::optional<double> ValueAtFixedOffsets(const Plan& plan, const std::vector<double>& checkpoints);

}  // namespace hedge::internal

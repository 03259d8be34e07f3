// ScheduleOptimizer: chooses WHEN the robots communicate (docs/model.md, "Checkpoint
// schedules"). The last checkpoint H ends the failure window and stays fixed; a schedule of K
// checkpoints is 0 < tau_1 < ... < tau_{K-1} < H (gaps >= min_gap), and its value E*(tau) is the
// planned expected reward with those checkpoints. E* has kinks and several local maxima, so the
// search is global: a dense scan for one free checkpoint, several starts refined by the
// envelope-theorem gradient of E* for more.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "hedge/planner.h"
#include "hedge/scenario.h"
#include "hedge/stop_condition.h"

namespace hedge {

enum class ScheduleTermination {
  kConverged,        // every refinement reached its tolerance
  kTimeLimit,        // Options::max_seconds (or the StopCondition's deadline) stopped it
  kEvaluationLimit,  // Options::max_evaluations planner solves were spent
  kCancelled,        // the StopCondition's token was cancelled
};
std::string_view ToString(ScheduleTermination termination);
// Inverse of ToString ("converged", "time_limit", "evaluation_limit", "cancelled"); throws
// std::invalid_argument naming the text.
ScheduleTermination ParseScheduleTermination(std::string_view text);

// One schedule and its planned expected reward E*(checkpoints).
struct ScheduleValue {
  // tau_1 < ... < tau_K; always ends with the horizon H.
  std::vector<double> checkpoints;
  double expected_reward = 0.0;
};

// One row of the per-count table (ScheduleOptimizer::Options::max_checkpoints).
struct ScheduleCount {
  int count = 0;
  ScheduleValue best;
  // best.expected_reward - cost * (count - 1).
  double net_reward = 0.0;
  ScheduleValue evenly_spaced;
  // True when the search for this count ended below the count below and the value is that of
  // the nested schedule (the count below's best with one checkpoint inserted): a checkpoint
  // added can only help, so E*_K never decreases with K.
  bool nested = false;
};

class ScheduleOptimizer {
 public:
  struct Options {
    // K, the number of checkpoints including H (K = 1: only H, nothing to choose).
    int checkpoints = 2;
    // > 0: optimise every count 1..max_checkpoints (the per-count table) and pick the count
    // with the best net reward; `checkpoints` is then ignored.
    int max_checkpoints = 0;
    // Cost C of each checkpoint before H in the net reward E*_K - C (K - 1).
    double cost = 0.0;
    // H, the last checkpoint; 0 takes the scenario's last checkpoint.
    double horizon = 0.0;
    // Minimum gap g between checkpoints (tau_1 >= g too); 0 only keeps them strictly increasing.
    double min_gap = 0.0;
    // Wall-clock budget; 0 means no limit. Past it the best schedule found so far is returned.
    double max_seconds = 0.0;
    // Planner solves (values of E*) budget; 0 means no limit.
    std::int64_t max_evaluations = 100000;
    // Points of the scan of tau_1 for one free checkpoint, evenly spaced over the allowed
    // interval: 399 points are H/400 apart, so no maximum narrower than H/200 slips through.
    int scan_points = 399;
    // With Options::checkpoints = K (no table), the counts below K only seed the search for K:
    // they get this coarser scan of tau_1, one refined start and a looser tolerance (the
    // planner can take a second per plan for three robots).
    int coarse_scan_points = 24;
    // Points per axis of the (tau_1, tau_2) grid for K = 3 (the heat map and the coarse scan
    // that seeds the gradient search); 0 skips the grid.
    int grid_points = 12;
    // Random schedules (seeded, reproducible) added as starts for K > 3.
    int random_starts = 8;
    // Starts refined by the gradient search per count, the best distinct ones first.
    int refined_starts = 3;
    // Gradient-ascent iterations per refined start.
    int max_gradient_iterations = 40;
    // Refinement stops when a step moves no checkpoint by more than this fraction of H.
    double time_tolerance = 1e-7;
    // Options of every inner planner solve. The schedule's value is exactly the value
    // Planner(planner).Solve gives it.
    Planner::Options planner;
    // Concurrent planner solves during scans; 0 means every hardware thread. The result does
    // not depend on it.
    int num_threads = 0;
    // Called now and then with (work done, work planned) for a progress bar; empty: none.
    std::function<void(std::int64_t, std::int64_t)> progress;

    // False (with the reason in *why) if some option is out of range.
    bool IsValid(std::string* why) const;
  };

  struct Summary {
    ScheduleTermination termination = ScheduleTermination::kConverged;
    std::string message;
    // Planner solves (one per schedule whose E* was computed; repeats are cached).
    std::int64_t evaluations = 0;
    // Exact evaluations (hedge::Evaluate) spent on gradients.
    std::int64_t gradient_evaluations = 0;
    // Accepted gradient steps over every refined start.
    int gradient_steps = 0;
    double seconds = 0.0;

    std::string BriefReport() const;
    std::string FullReport() const;
  };

  // A value of E* over (tau_1, tau_2) for K = 3: value[i * tau.size() + j] at (tau[i], tau[j]),
  // NaN where the schedule is not allowed (tau_1 >= tau_2 or a gap below min_gap).
  struct HeatMap {
    std::vector<double> tau;
    std::vector<double> value;
  };

  struct Result {
    double horizon = 0.0;
    // The best schedule (of Options::checkpoints, or of the best count) and its plan.
    ScheduleValue best;
    Plan plan;
    // The scenario's own schedule when it has the same number of checkpoints (and ends at H).
    std::optional<ScheduleValue> given;
    // K evenly spaced checkpoints H / K, 2 H / K, ..., H.
    ScheduleValue evenly_spaced;
    // One row per count 1..max_checkpoints (or 1..checkpoints: the search for K starts from
    // the best of K - 1, so every smaller count is solved on the way).
    std::vector<ScheduleCount> by_count;
    int best_count = 0;
    // K = 2: (tau_1, E*) at every scan point, in increasing tau_1, optimum included.
    std::vector<std::pair<double, double>> landscape;
    // K = 3 (and grid_points > 0): the grid.
    HeatMap heat_map;
    Summary summary;
  };

  ScheduleOptimizer() = default;
  // Throws std::invalid_argument naming the option when options.IsValid fails.
  explicit ScheduleOptimizer(Options options);
  const Options& options() const { return options_; }

  // Throws ScenarioError for an invalid scenario, and std::invalid_argument naming the value
  // for a schedule that cannot exist: no checkpoints and no horizon, or a min_gap that leaves
  // no room for K checkpoints before H.
  Result Optimize(const Scenario& scenario, const StopCondition& stop = {}) const;

 private:
  Options options_;
};

// The horizon H the optimizer uses for `scenario` (options.horizon, else its last checkpoint);
// throws std::invalid_argument when there is none or it is not > 0.
double ScheduleHorizon(const Scenario& scenario, double horizon_option);
// K checkpoints H / K, ..., H.
std::vector<double> EvenlySpacedSchedule(int count, double horizon);

}  // namespace hedge

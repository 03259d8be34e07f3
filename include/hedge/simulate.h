// Simulator: Monte Carlo execution of a policy exactly as the robots would drive it
// (docs/model.md), the independent check of Evaluate. It never calls the evaluator: it draws
// failure times, walks the belief tree along the knowledge states the robots actually reach, and
// totals the counted reward.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "hedge/belief_tree.h"
#include "hedge/policy.h"
#include "hedge/scenario.h"
#include "hedge/stop_condition.h"

namespace hedge {

enum class SimulationTermination {
  kCompleted,  // every requested trial ran
  kTimeLimit,  // Options::max_seconds ran out first; the summary covers the trials that ran
  kCancelled,  // Options::progress asked to stop; the summary covers the trials that ran
};
// A summary's termination as printed and written to JSON (never read back, so no parser).
std::string_view ToString(SimulationTermination termination);

namespace internal {
struct SimulationProgram;
}  // namespace internal

class Simulator {
 public:
  // Requests beyond this are refused (a day of simulation at 10 million trials a second).
  static constexpr std::int64_t kMaxTrials = 1'000'000'000'000;

  struct Options {
    // Independent trials; the standard error shrinks as 1/sqrt(trials).
    std::int64_t trials = 1'000'000;
    // Trial t's failure times depend only on (seed, t): the same seed gives the same numbers
    // whatever `threads` is, and two policies run with one seed see the same failures.
    std::uint64_t seed = 1;
    // Worker threads; 0 uses every hardware thread. Never changes the numbers. (`threads` is the
    // deprecated spelling, kept for one release: both names are the same storage.)
    union {
      int num_threads = 0;
      [[deprecated("use num_threads")]] int threads;
    };
    // Log-spaced points of the running average (trial 1 to the last), for convergence plots;
    // 0 records none.
    int running_average_points = 100;
    // Wall-clock budget in seconds, 0 for none; when it runs out the run stops early (termination
    // kTimeLimit) and reports the trials done, which are still a deterministic prefix.
    double max_seconds = 0.0;
    // Called about ten times a second on the calling thread with (trials done, trials
    // requested); returning false stops the run (kCancelled). For progress bars.
    std::function<bool(std::int64_t done, std::int64_t total)> progress;

    // False (with the reason, naming the field and value, in *why) if some option is out of
    // range.
    bool IsValid(std::string* why) const;
  };

  struct RunningAveragePoint {
    std::int64_t trial = 0;  // trials averaged
    double mean = 0.0;
  };

  struct Summary {
    SimulationTermination termination = SimulationTermination::kCompleted;
    std::string message;
    // Trials run (the requested number unless the run stopped early).
    std::int64_t trials = 0;
    std::int64_t requested_trials = 0;
    std::uint64_t seed = 0;
    union {
      int num_threads = 0;
      [[deprecated("use num_threads")]] int threads;
    };
    // Mean counted reward per trial, the sample standard deviation of one trial's reward, and
    // the standard error of the mean (standard_deviation / sqrt(trials)); both NaN (undefined)
    // after a single trial, and so is ci95.
    double mean = 0.0;
    double standard_deviation = 0.0;
    double standard_error = 0.0;
    // mean -/+ 1.96 standard errors (normal approximation).
    std::array<double, 2> ci95 = {0.0, 0.0};
    // Ascending trial counts, log-spaced, the last one `trials` with mean `mean`.
    std::vector<RunningAveragePoint> running_average;
    double seconds = 0.0;
    double trials_per_second = 0.0;

    std::string BriefReport() const;
    std::string FullReport() const;
  };

  // Compiles what a trial needs (every knowledge state's survivors-to-child table, every
  // finish and leaf route with its reward and report checkpoint) once. Throws ScenarioError
  // (every problem) if the scenario is invalid, and std::invalid_argument, naming the problem,
  // if the tree or policy does not belong to it, a waypoint or finish is out of reach, or a
  // fixed route is not allowed.
  // Copies share the compiled program, which never changes: one Simulator may Run on several
  // threads at once.
  Simulator(const Scenario& scenario, const BeliefTree& tree, const Policy& policy);

  // Runs options.trials trials on options.num_threads threads. `stop` is checked before each
  // block of trials (a few milliseconds of them): past it the run ends with the trials done, as
  // at max_seconds or a progress callback's false (termination kTimeLimit or kCancelled). Throws
  // std::invalid_argument when !options.IsValid.
  Summary Run(const Options& options, const StopCondition& stop = {}) const;

  // One run split over processes or machines (python/hedge/campaign.py). Run adds the trials up
  // in blocks fixed by options.trials alone, so blocks run anywhere and combined in order give
  // Run's numbers bit for bit. A share holds the sums of blocks [first_block, first_block +
  // sums.size()).
  struct Share {
    std::int64_t first_block = 0;
    // The pilot mean (the first 256 trials) every sum is taken about.
    double shift = 0.0;
    // Per block, the sums of (reward - shift) and of its square.
    std::vector<double> sums;
    std::vector<double> squares;
    // At each running-average point inside these blocks, in order, its block's sum so far.
    std::vector<double> partials;
  };
  // The number of blocks a run of `trials` trials is added up in.
  static std::int64_t NumBlocks(std::int64_t trials);
  // Blocks [first_block, end_block) of Run(options), on the calling thread (options.num_threads,
  // max_seconds and progress are not used). Throws std::invalid_argument for an empty range or
  // one outside the run.
  Share RunShare(const Options& options, std::int64_t first_block, std::int64_t end_block) const;
  // Run(options)'s summary (but seconds, threads and message) from shares that cover every
  // block exactly once, in any order; throws std::invalid_argument naming what does not fit.
  static Summary Combine(const Options& options, const std::vector<Share>& shares);
  // Run(options)'s summary (but seconds, threads and message) when trial t's reward is
  // rewards[t]: the same blocks, pilot shift and order of additions, so bit for bit the same
  // numbers for the same rewards. For trials computed another way (OnlineSimulator). Throws
  // std::invalid_argument unless rewards.size() == options.trials.
  static Summary SummariseAsRun(const Options& options, std::span<const double> rewards);

  // The counted reward of trial `trial` of a run with `seed`: one term of Run's mean.
  double Trial(std::uint64_t seed, std::int64_t trial) const;
  // The failure times trial `trial` of a run with `seed` draws, one per robot; infinity for a
  // robot that survives the last checkpoint (after it nobody fails).
  std::vector<double> FailureTimes(std::uint64_t seed, std::int64_t trial) const;
  // The counted reward when robot i fails at failure_times[i] (infinity: never), by the same
  // walk as a trial. For hand-made cases; throws std::invalid_argument on a size mismatch.
  double Reward(std::span<const double> failure_times) const;
  // Replays given failure times instead of sampling (hedge simulate --failure-times): trial t
  // is Reward(failure_times[t]). options.trials and seed are not used (the summary's trials
  // are failure_times.size(), its seed 0), nor threads, max_seconds and progress (a replay is
  // as fast as reading its file). Throws std::invalid_argument for no trials or a trial of the
  // wrong size.
  Summary Replay(std::span<const std::vector<double>> failure_times, const Options& options) const;

 private:
  std::shared_ptr<const internal::SimulationProgram> program_;
};

using SimulationSummary = Simulator::Summary;

// The summary of the given per-trial rewards, in trial order: mean = their sum in order over
// their number, the two-pass sample deviation, running averages at options'
// running_average_points log-spaced points; trials and requested_trials = rewards.size(),
// seed = options.seed. Termination kCompleted; timing and threads are the caller's. No rewards
// (a run stopped before its first trial ended) give trials 0 and a NaN (undefined) mean,
// spread and ci95.
SimulationSummary SummariseRewards(std::span<const double> rewards,
                                   const Simulator::Options& options);

// Simulator(scenario, tree, policy).Run(options).
SimulationSummary Simulate(const Scenario& scenario, const BeliefTree& tree, const Policy& policy,
                           const Simulator::Options& options = {});

}  // namespace hedge

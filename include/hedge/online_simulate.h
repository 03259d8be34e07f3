// OnlineSimulator: Monte Carlo of any MissionPolicy (hedge/mission.h), deciding again at every
// checkpoint of every trial from what the team knows there, and executing the orders exactly
// as docs/model.md says the robots drive. Where no belief tree can be built (20-100 robots) it
// is the only way to score a policy; on small teams, with PlanPolicy, it gives the tree
// Simulator's numbers bit for bit (the same failures for a seed, the same sums).
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "hedge/mission.h"
#include "hedge/scenario.h"
#include "hedge/simulate.h"
#include "hedge/stop_condition.h"

namespace hedge {

// One trial as it ran (hedge simulate --trace).
struct TrialTrace {
  struct Checkpoint {
    int checkpoint = 0;  // j
    double time = 0.0;   // tau_j
    // The robots alive and unfinished there, as the team knows them, ascending, with where
    // they are.
    std::vector<std::pair<int, Eigen::Vector2d>> positions;
  };
  // A destination a robot reached alive (whether it lived to report it or not).
  struct Completion {
    int robot = -1;
    int destination = -1;
    double time = 0.0;         // arrival
    double reported_at = 0.0;  // the checkpoint time it reports at (tau_k after the last)
    bool counted = false;      // alive when reporting
    double reward = 0.0;       // M_d - c * time
  };
  std::int64_t trial = 0;
  double reward = 0.0;  // the counted total
  std::vector<Checkpoint> checkpoints;
  std::vector<Completion> completions;
};

namespace internal {
struct OnlineProgram;
}  // namespace internal

class OnlineSimulator {
 public:
  struct Options {
    // Orders remembered per mission state, shared by the threads (the policy is deterministic,
    // so a repeated state is answered from memory; every trial starts in the same state). 0
    // remembers none.
    std::int64_t max_cached_decisions = 200'000;
    // How far beyond its reach a waypoint or a finish may be (rounding of the optimiser's
    // points on the rim of a disc), as the tree Simulator allows.
    double reach_tolerance = 1e-6;

    bool IsValid(std::string* why) const;
  };

  // Keeps a copy of the scenario and a reference to `policy`, which must outlive the
  // simulator and answer Next from several threads at once. Throws ScenarioError for an invalid
  // scenario, std::invalid_argument for invalid options.
  OnlineSimulator(const Scenario& scenario, const MissionPolicy& policy, const Options& options);
  OnlineSimulator(const Scenario& scenario, const MissionPolicy& policy)
      : OnlineSimulator(scenario, policy, Options{}) {}

  // options.trials trials on options.num_threads threads, trial t's failures those of the tree
  // Simulator's trial t for options.seed. A completed run's summary is
  // Simulator::SummariseAsRun of the trials' rewards (so it never depends on the threads); a
  // run stopped by max_seconds, progress or `stop` (checked about ten times a second)
  // summarises the leading trials done, in order. The trials in progress then are dropped: their
  // decisions get the stop (MissionPolicy::Next with a StopCondition), so a policy that searches
  // returns at once. A stop before the first trial ended leaves none: trials 0, and the mean,
  // the spread and ci95 NaN (undefined). Throws
  // std::invalid_argument for invalid options and for orders the model does not allow
  // (naming the trial, checkpoint, robot and order).
  Simulator::Summary Run(const Simulator::Options& options, const StopCondition& stop = {}) const;
  // The rewards of trials [first, end) of a run with `seed`, in order, on `threads` threads (0:
  // all): shares of a run for other processes or machines; Simulator::SummariseAsRun of all
  // of them in order is Run's summary. `stop` is checked first and then about ten times a
  // second: past it the rewards are those of the leading trials done (possibly none).
  std::vector<double> Rewards(std::uint64_t seed, std::int64_t first, std::int64_t end, int threads,
                              const StopCondition& stop = {}) const;
  // The rewards of the given failure times' trials, in order (past `stop`, as above).
  std::vector<double> Rewards(std::span<const std::vector<double>> failure_times, int threads,
                              const StopCondition& stop = {}) const;
  // Traces of trials [first, end) of a run with `seed`, or of the given failure times' trials,
  // in order, on `threads` threads (0: all); past `stop`, the leading ones done (possibly none).
  std::vector<TrialTrace> Traces(std::uint64_t seed, std::int64_t first, std::int64_t end,
                                 int threads, const StopCondition& stop = {}) const;
  std::vector<TrialTrace> Traces(std::span<const std::vector<double>> failure_times, int threads,
                                 const StopCondition& stop = {}) const;
  // Replays given failure times (times[trial][robot], infinity: survives): summary as
  // SummariseRewards (seed 0), on options.num_threads threads; stopped as Run is.
  Simulator::Summary Replay(std::span<const std::vector<double>> failure_times,
                            const Simulator::Options& options,
                            const StopCondition& stop = {}) const;

  // Trial `trial` of a run with `seed`: its reward, and its trace.
  double Trial(std::uint64_t seed, std::int64_t trial) const;
  TrialTrace Trace(std::uint64_t seed, std::int64_t trial) const;
  // The same for given failure times (infinity: never); `trial` only labels the trace.
  double Reward(std::span<const double> failure_times) const;
  TrialTrace TraceOf(std::span<const double> failure_times, std::int64_t trial = 0) const;
  // The failure times trial `trial` of a run with `seed` draws (Simulator::FailureTimes').
  std::vector<double> FailureTimes(std::uint64_t seed, std::int64_t trial) const;

  // Calls of the policy's Next so far (decisions not answered from memory), for benchmarks.
  std::int64_t policy_calls() const;

 private:
  std::shared_ptr<internal::OnlineProgram> program_;
};

// Two policies on the same trials (common random numbers): the mean of a[t] - b[t] and its
// standard error (the paired one: the deviation of the differences over sqrt(trials); NaN
// for one trial). Throws std::invalid_argument unless both have the same non-zero size.
struct PairedDifference {
  std::int64_t trials = 0;
  double mean = 0.0;
  double standard_error = 0.0;
};
PairedDifference Paired(std::span<const double> a, std::span<const double> b);

// One line of a --trace file, without the newline: {"trial": 0, "reward": 12.3,
// "checkpoints": [{"time": 0.0, "positions": {"r1": [x, y], ...}}, ...], "completions":
// [{"robot": "r1", "destination": "d2", "time": 7.3, "reported_at": 8.0, "counted": true,
// "reward": 7.7}]} with the scenario's names, numbers to 17 significant digits.
std::string TraceJsonLine(const Scenario& scenario, const TrialTrace& trace);

}  // namespace hedge

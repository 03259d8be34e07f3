// What Simulator and OnlineSimulator share: the random failures of a Monte Carlo trial, so that
// trial t of a run with one seed has the same failures in both (and in every thread), and how
// a run that stopped early is reported.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "hedge/failure_rate.h"
#include "hedge/simulate.h"
#include "hedge/stop_condition.h"

namespace hedge::internal {

// Robot `robot`'s 63-bit uniform draw in trial `trial` of a run with `seed` (counter-based: any
// trial can be drawn alone).
std::uint64_t TrialDraw(std::uint64_t seed, std::int64_t trial, int num_robots, int robot);
// A robot with rate `failure_rate` is alive at `time` iff its draw is below this
// (exp(-integral of the rate over (0, time]) * 2^63; exactly 2^63, which every draw is below,
// at survival 1).
std::uint64_t SurvivalThreshold(const FailureRate& failure_rate, double time);
// The failure times of a trial, one per robot, by inverting each robot's cumulative hazard at
// its draw (the same draw as the thresholds: T > tau iff the draw is below tau's threshold):
// infinity for a robot alive at `last` (tau_k).
std::vector<double> TrialFailureTimes(std::span<const FailureRate> failure_rates, double last,
                                      std::uint64_t seed, std::int64_t trial);

// A run's Summary::message: `ran` of `trials` trials on `threads` threads, or where it stopped
// (max_seconds 0 with kTimeLimit: the caller's deadline).
std::string RunMessage(SimulationTermination termination, double max_seconds, std::int64_t ran,
                       std::int64_t trials, int threads);
// How a run the caller's stop condition ended (kNone: it did not) is reported.
SimulationTermination TerminationOf(StopCondition::Reason reason);

}  // namespace hedge::internal

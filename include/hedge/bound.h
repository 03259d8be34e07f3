// An upper bound on the expected reward of every checkpoint policy (docs/model.md "An upper
// bound: the failure times known in advance"), to say how far a plan can be from the optimum
// when the optimum itself is out of reach (teams of 10 and more robots).
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "hedge/scenario.h"
#include "hedge/stop_condition.h"

namespace hedge {

// A sampled bound's one-sided confidence level and its standard normal quantile.
inline constexpr double kSampledBoundConfidence = 0.95;
inline constexpr double kSampledBoundZ = 1.6448536269514722;

struct Bound {
  // E[clairvoyant reward] (exact), or its sample mean plus z * standard error (sampled), or
  // the all-alive matching (when too few samples were drawn): never below any policy's
  // expected reward (with probability `confidence` when sampled).
  double value = 0.0;
  // "clairvoyant-exact", "clairvoyant-sampled", "clairvoyant-partial" (the enumeration was
  // stopped: the patterns enumerated, the rest of the probability at the all-alive matching)
  // or "no-failure" (the all-alive matching, which bounds every trial: the deterministic
  // fallback when sampling was stopped early).
  std::string method;
  // The one-sided confidence level of a sampled bound; empty for the exact ones.
  std::optional<double> confidence;
  // Sampled: the sample mean and its standard error (value = mean + z * standard_error).
  double mean = 0.0;
  double standard_error = 0.0;
  // Exact: the failure patterns enumerated; sampled: the trials drawn.
  std::int64_t num_patterns = 0;
  std::int64_t num_samples = 0;
  // The max-weight matching with every robot alive (the bound of every single trial).
  double no_failure_value = 0.0;
  double seconds = 0.0;
};

struct BoundOptions {
  // Enumerate the failure patterns exactly when there are at most this many (each costs one
  // assignment of the robots to the destinations); otherwise sample.
  std::int64_t max_exact_patterns = 1 << 16;
  // Trials of the sampled bound (each one assignment; about 1 ms at 100 robots).
  int num_samples = 1000;
  // Seed of the sampled bound's failure times: the same seed gives the same bound.
  std::uint64_t seed = 1;

  // False (with every problem, one per line, in *why) if an option is out of range.
  bool IsValid(std::string* why) const;
};

// The clairvoyant bound of docs/model.md. Throws ScenarioError for an invalid scenario and
// std::invalid_argument for invalid options. `stop` ends the enumeration or the sampling early,
// within 64 patterns or 16 samples; the result is still a bound, looser: "clairvoyant-partial",
// or the samples drawn (with fewer than 2, the no-failure matching).
Bound UpperBound(const Scenario& scenario, const BoundOptions& options = {},
                 const StopCondition& stop = {});

}  // namespace hedge

// The clairvoyant upper bound (docs/model.md "An upper bound: the failure times known in
// advance"): per failure pattern, the best matching of robots to destinations with the rewards
// of their fastest drives, counted only when the robot lives to report them.
#include "hedge/bound.h"

#include <fmt/format.h>

#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "hedge/assignment.h"
#include "model/leaf_rules.h"

namespace hedge {
namespace {

constexpr double kConfidence = kSampledBoundConfidence;
constexpr double kZ95 = kSampledBoundZ;

// For every robot and destination: the largest reward of a completion, M_d - c * t_min with
// t_min = |d - r_i| / v_i, clipped at 0 (idling earns 0, and a bound may leave any pair out),
// and the checkpoint at which the fastest completion is reported (every later completion
// reports at this one or later, so the robot must be alive there).
struct PairTable {
  Eigen::MatrixXd reward;
  std::vector<std::vector<int>> report;  // report[i][d]
};

PairTable Pairs(const Scenario& s) {
  PairTable table;
  table.reward.resize(s.num_robots(), s.num_destinations());
  table.report.assign(s.num_robots(), std::vector<int>(s.num_destinations(), 0));
  for (int i = 0; i < s.num_robots(); ++i) {
    for (int d = 0; d < s.num_destinations(); ++d) {
      const internal::Drive drive = internal::DriveTo(s, i, 0, s.robots[i].start, d);
      table.reward(i, d) = std::max(0.0, drive.reward);
      table.report[i][d] = drive.report;
    }
  }
  return table;
}

// Robot i's failure classes: the distinct report checkpoints r_1 < ... < r_q of its pairs cut
// its failure time into q + 1 classes (dead by tau_{r_1}, alive at tau_{r_1} but dead by
// tau_{r_2}, ..., alive at tau_{r_q}); within a class the same pairs count. Class c keeps the
// pairs whose report checkpoint is among the first c thresholds.
struct RobotClasses {
  std::vector<int> thresholds;      // r_1 < ... < r_q (report 0 = k = 0: always alive)
  std::vector<double> probability;  // q + 1 entries
};

RobotClasses Classes(const Scenario& s, int robot, const std::vector<int>& reports) {
  RobotClasses c;
  c.thresholds = reports;
  std::sort(c.thresholds.begin(), c.thresholds.end());
  c.thresholds.erase(std::unique(c.thresholds.begin(), c.thresholds.end()), c.thresholds.end());
  const int q = static_cast<int>(c.thresholds.size());
  c.probability.assign(q + 1, 0.0);
  double previous = 1.0;  // alive at tau_0
  for (int t = 0; t < q; ++t) {
    const double alive = s.SurvivalProbability(robot, 0, c.thresholds[t]);
    c.probability[t] = previous - alive;
    previous = alive;
  }
  c.probability[q] = previous;
  return c;
}

// The matching value when robot i is in class cls[i]: pairs that need it alive later are 0.
double PatternValue(const PairTable& pairs, const std::vector<RobotClasses>& classes,
                    const std::vector<int>& cls, Eigen::MatrixXd& scratch) {
  scratch = pairs.reward;
  for (int i = 0; i < scratch.rows(); ++i) {
    const RobotClasses& c = classes[i];
    if (cls[i] == static_cast<int>(c.thresholds.size())) continue;  // alive throughout
    // Alive at the first cls[i] thresholds only.
    const int last_alive = cls[i] == 0 ? -1 : c.thresholds[cls[i] - 1];
    for (int d = 0; d < scratch.cols(); ++d) {
      if (pairs.report[i][d] > last_alive) scratch(i, d) = 0.0;
    }
  }
  return MaxRewardAssignment(scratch).total_reward;
}

// Every class pattern with its probability (clairvoyant-exact); stopped early, the patterns
// not reached count at the no-failure matching (clairvoyant-partial).
void EnumeratePatterns(const PairTable& pairs, const std::vector<RobotClasses>& classes,
                       const StopCondition& stop, Bound& bound) {
  const int n = static_cast<int>(classes.size());
  Eigen::MatrixXd scratch;
  // Odometer over the classes; patterns of probability 0 (a robot that never fails has
  // only its last class) are skipped.
  std::vector<int> cls(n, 0);
  double total = 0.0, enumerated = 0.0;  // sum of p * value and of p so far
  bool stopped = false;
  for (;;) {
    // 64 patterns are well under a millisecond even at 16 robots.
    if (bound.num_patterns % 64 == 0 && stop.ShouldStop()) {
      stopped = true;
      break;
    }
    double probability = 1.0;
    for (int i = 0; i < n && probability > 0.0; ++i) probability *= classes[i].probability[cls[i]];
    if (probability > 0.0) total += probability * PatternValue(pairs, classes, cls, scratch);
    enumerated += probability;
    ++bound.num_patterns;
    int i = 0;
    while (i < n && ++cls[i] == static_cast<int>(classes[i].probability.size())) cls[i++] = 0;
    if (i == n) break;
  }
  if (stopped) {
    // Every pattern not enumerated is worth at most the no-failure matching: still a bound.
    total += std::max(0.0, 1.0 - enumerated) * bound.no_failure_value;
    bound.value = bound.mean = std::min(total, bound.no_failure_value);
    bound.method = "clairvoyant-partial";
  } else {
    bound.value = bound.mean = total;
    bound.method = "clairvoyant-exact";
  }
}

// options.num_samples class patterns drawn at random (clairvoyant-sampled); stopped before two,
// the no-failure matching.
void SamplePatterns(const PairTable& pairs, const std::vector<RobotClasses>& classes,
                    const BoundOptions& options, const StopCondition& stop, Bound& bound) {
  const int n = static_cast<int>(classes.size());
  Eigen::MatrixXd scratch;
  // Each trial draws every robot's class from its probabilities (the interval its failure
  // time falls in is all that matters).
  std::mt19937_64 rng(options.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<int> cls(n, 0);
  double sum = 0.0, sum_squares = 0.0;
  std::int64_t drawn = 0;
  for (; drawn < options.num_samples; ++drawn) {
    if (drawn % 16 == 0 && stop.ShouldStop()) break;
    for (int i = 0; i < n; ++i) {
      double u = unit(rng);
      const std::vector<double>& p = classes[i].probability;
      int c = 0;
      while (c + 1 < static_cast<int>(p.size()) && u >= p[c]) u -= p[c++];
      cls[i] = c;
    }
    const double value = PatternValue(pairs, classes, cls, scratch);
    sum += value;
    sum_squares += value * value;
  }
  bound.num_samples = drawn;
  if (drawn < 2) {
    bound.value = bound.mean = bound.no_failure_value;
    bound.method = "no-failure";
  } else {
    const double mean = sum / drawn;
    const double variance = std::max(0.0, (sum_squares - drawn * mean * mean) / (drawn - 1));
    bound.mean = mean;
    bound.standard_error = std::sqrt(variance / drawn);
    bound.method = "clairvoyant-sampled";
    bound.confidence = kConfidence;
    // Every trial is at most the no-failure matching, so the smaller of the two is still a
    // bound at the same confidence.
    bound.value = std::min(mean + kZ95 * bound.standard_error, bound.no_failure_value);
  }
}

}  // namespace

bool BoundOptions::IsValid(std::string* why) const {
  std::vector<std::string> problems;
  if (max_exact_patterns < 0) {
    problems.push_back(fmt::format("max_exact_patterns = {}: must be >= 0", max_exact_patterns));
  }
  if (num_samples < 2) {
    problems.push_back(fmt::format("num_samples = {}: must be >= 2", num_samples));
  }
  if (why != nullptr) {
    why->clear();
    for (const std::string& p : problems) *why += (why->empty() ? "" : "\n") + p;
  }
  return problems.empty();
}

Bound UpperBound(const Scenario& scenario, const BoundOptions& options, const StopCondition& stop) {
  const auto start = std::chrono::steady_clock::now();
  std::string why;
  if (!scenario.IsValid(&why)) throw ScenarioError({why});
  if (!options.IsValid(&why)) throw std::invalid_argument("BoundOptions: " + why);
  const int n = scenario.num_robots();
  const PairTable pairs = Pairs(scenario);
  std::vector<RobotClasses> classes;
  for (int i = 0; i < n; ++i) classes.push_back(Classes(scenario, i, pairs.report[i]));

  Bound bound;
  bound.no_failure_value = MaxRewardAssignment(pairs.reward).total_reward;

  // Patterns: the product of the class counts, saturating past the limit.
  std::int64_t patterns = 1;
  for (const RobotClasses& c : classes) {
    const auto count = static_cast<std::int64_t>(c.probability.size());
    patterns = patterns > options.max_exact_patterns / count ? options.max_exact_patterns + 1
                                                             : patterns * count;
  }
  if (patterns <= options.max_exact_patterns) {
    EnumeratePatterns(pairs, classes, stop, bound);
  } else {
    SamplePatterns(pairs, classes, options, stop, bound);
  }
  bound.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return bound;
}

}  // namespace hedge

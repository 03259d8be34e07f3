#include "hedge/simulate.h"

#include <algorithm>
#include <atomic>
#include <bit>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <functional>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <thread>

#include <fmt/format.h>

#include "enum_names.h"
#include "model/leaf_rules.h"
#include "model/scenario_rules.h"
#include "analysis/trial_draws.h"

namespace hedge {
namespace internal {

// What a trial walks: the belief tree reduced to survivor tests and payouts. Each test and
// payout carries its own threshold so that a trial touches only the nodes on its path.
struct SimulationProgram {
  int num_robots = 0;
  int num_checkpoints = 0;
  std::vector<double> checkpoint_times;  // tau_0 = 0, ..., tau_k
  std::vector<FailureRate> failure_rates;

  // "Is `robot` alive at tau_checkpoint?": in a trial, iff its 63-bit uniform draw is below
  // `threshold` = exp(-Lambda(tau_checkpoint)) * 2^63 (Lambda the cumulative hazard), so a
  // trial needs no logarithm.
  struct Test {
    std::uint64_t threshold = 0;
    int robot = 0;
    int checkpoint = 0;
  };
  // A reward that counts iff its robot is alive at the checkpoint where it reports.
  struct Payout {
    Test alive;
    double reward = 0.0;
  };
  // One per tree node, same ids. Decision nodes have tests_count > 0, one test per alive robot
  // at the next checkpoint: the child is children[children_begin + bits], bit r set iff test r
  // passes. Payouts: a decision node's finishes, an outcome's routes.
  struct Node {
    int tests_begin = 0;
    int tests_count = 0;
    int children_begin = 0;
    int payouts_begin = 0;
    int payouts_count = 0;
  };
  std::vector<Node> nodes;
  std::vector<Test> tests;
  std::vector<int> children;
  std::vector<Payout> payouts;

  Test MakeTest(int robot, int checkpoint) const {
    return {SurvivalThreshold(failure_rates[robot], checkpoint_times[checkpoint]), robot,
            checkpoint};
  }

  template <typename Alive>
  double Walk(const Alive& alive) const {
    double total = 0.0;
    int id = 0;
    for (;;) {
      const Node& node = nodes[id];
      const Payout* payout = payouts.data() + node.payouts_begin;
      for (int q = 0; q < node.payouts_count; ++q) {
        // Multiplied, not branched on: whether a robot survives is a coin flip per trial.
        total += payout[q].reward * static_cast<double>(alive(payout[q].alive));
      }
      if (node.tests_count == 0) return total;
      const Test* test = tests.data() + node.tests_begin;
      unsigned bits = 0;
      for (int r = 0; r < node.tests_count; ++r) bits |= static_cast<unsigned>(alive(test[r])) << r;
      id = children[node.children_begin + bits];
    }
  }
};

namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// Counter-based randomness: SplitMix64's output function applied to key + counter * gamma,
// i.e. SplitMix64 jumped to position `counter`. Any trial can be drawn alone, in any order.
constexpr std::uint64_t kGamma = 0x9e3779b97f4a7c15ull;

inline std::uint64_t Mix(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

inline std::uint64_t StreamKey(std::uint64_t seed) { return Mix(seed + kGamma); }

// Robot i's 63-bit uniform draw in trial t.
inline std::uint64_t Draw(std::uint64_t key, std::int64_t trial, int num_robots, int robot) {
  const std::uint64_t counter =
      static_cast<std::uint64_t>(trial) * static_cast<std::uint64_t>(num_robots) +
      static_cast<std::uint64_t>(robot);
  return Mix(key + counter * kGamma) >> 1;
}

constexpr int kMaxThreads = 1024;
constexpr int kMaxRunningAveragePoints = 1'000'000;

// The spread of `count` trials' rewards from their sample variance, and the 95% interval of
// summary.mean: Run's blocks and Replay's rewards alike. One trial says nothing about the
// spread: undefined, not 0 (which would claim certainty); `variance` is then not read.
void SetSpread(SimulationSummary& summary, double count, double variance) {
  if (count > 1) {
    summary.standard_deviation = std::sqrt(variance);
    summary.standard_error = summary.standard_deviation / std::sqrt(count);
  } else {
    summary.standard_deviation = std::numeric_limits<double>::quiet_NaN();
    summary.standard_error = std::numeric_limits<double>::quiet_NaN();
  }
  constexpr double kZ95 = 1.959963984540054;
  summary.ci95 = {summary.mean - kZ95 * summary.standard_error,
                  summary.mean + kZ95 * summary.standard_error};
}

// Trial counts 1 = t_0 < ... < t_last = trials, evenly spaced in log(t).
std::vector<std::int64_t> LogSpacedPoints(std::int64_t trials, int count) {
  // Exactly min(count, trials) points (docs/cli.md: "at 100 log-spaced trial counts"): where the
  // first log steps round to the same integer, the next integer is taken instead.
  std::vector<std::int64_t> points;
  if (count <= 0) return points;
  const std::int64_t n = std::min<std::int64_t>(count, trials);
  const double log_trials = std::log(static_cast<double>(trials));
  for (std::int64_t p = 0; p < n; ++p) {
    const double fraction = n == 1 ? 1.0 : static_cast<double>(p) / static_cast<double>(n - 1);
    std::int64_t t = std::llround(std::exp(log_trials * fraction));
    if (!points.empty()) t = std::max(t, points.back() + 1);
    t = std::clamp<std::int64_t>(t, 1, trials - (n - 1 - p));
    points.push_back(t);
  }
  points.back() = trials;
  return points;
}

}  // namespace
}  // namespace internal

namespace {
constexpr internal::EnumNames<SimulationTermination, 3> kSimulationTerminationNames = {{
    {SimulationTermination::kCompleted, "completed"},
    {SimulationTermination::kTimeLimit, "time_limit"},
    {SimulationTermination::kCancelled, "cancelled"},
}};
static_assert(internal::IsCompleteTable(kSimulationTerminationNames));
}  // namespace

std::string_view ToString(SimulationTermination termination) {
  return internal::NameOf(kSimulationTerminationNames, termination);
}

bool Simulator::Options::IsValid(std::string* why) const {
  auto fail = [why](std::string message) {
    if (why) *why = std::move(message);
    return false;
  };
  if (trials < 1 || trials > kMaxTrials) {
    return fail(fmt::format("trials = {}: must be between 1 and {}", trials, kMaxTrials));
  }
  if (num_threads < 0 || num_threads > internal::kMaxThreads) {
    return fail(fmt::format("num_threads = {}: must be between 0 (all hardware threads) and {}",
                            num_threads, internal::kMaxThreads));
  }
  if (running_average_points < 0 || running_average_points > internal::kMaxRunningAveragePoints) {
    return fail(fmt::format("running_average_points = {}: must be between 0 and {}",
                            running_average_points, internal::kMaxRunningAveragePoints));
  }
  if (!std::isfinite(max_seconds) || max_seconds < 0.0) {
    return fail(
        fmt::format("max_seconds = {}: must be finite and >= 0 (0: no limit)", max_seconds));
  }
  return true;
}

std::string Simulator::Summary::BriefReport() const {
  return fmt::format(
      "hedge simulate: {}, {} trials, mean {:.6f} +- {:.6f} (95% [{:.6f}, {:.6f}]), "
      "{:.3f} s, {:.3g} trials/s",
      ToString(termination), trials, mean, standard_error, ci95[0], ci95[1], seconds,
      trials_per_second);
}

std::string Simulator::Summary::FullReport() const {
  return fmt::format(
      "Simulation summary\n"
      "  termination          {}\n"
      "  message              {}\n"
      "  trials               {} of {}\n"
      "  seed                 {}\n"
      "  threads              {}\n"
      "  mean                 {:.9f}\n"
      "  standard deviation   {:.9f}\n"
      "  standard error       {:.9f}\n"
      "  95% interval         [{:.9f}, {:.9f}]\n"
      "  seconds              {:.6f}\n"
      "  trials per second    {:.4g}\n",
      ToString(termination), message, trials, requested_trials, seed, num_threads, mean,
      standard_deviation, standard_error, ci95[0], ci95[1], seconds, trials_per_second);
}

namespace {

// What the simulator needs of its input before compiling it: a valid scenario, and a tree and
// a policy that belong to it and can be driven.
void CheckSimulatorInput(const Scenario& scenario, const BeliefTree& tree, const Policy& policy) {
  internal::ThrowIfInvalid(scenario);
  const int n = scenario.num_robots();
  const int m = scenario.num_destinations();
  if (n > 32) {  // RobotSet's width; a trial keeps one draw per robot on the stack
    throw std::invalid_argument(fmt::format("Simulator: {} robots; at most 32 are supported", n));
  }
  if (tree.num_robots() != n || tree.num_destinations() != m || tree.num_nodes() == 0) {
    throw std::invalid_argument(fmt::format(
        "Simulator: the tree has {} robots, {} destinations and {} nodes; the scenario has {} "
        "robots and {} destinations",
        tree.num_robots(), tree.num_destinations(), tree.num_nodes(), n, m));
  }
  if (std::string why; !PolicyFits(scenario, tree, policy, &why)) {
    throw std::invalid_argument("Simulator: " + why);
  }
  // Robots cannot be where they cannot drive to, to the slack the plan reader allows.
  if (std::string why; !IsDrivable(scenario, tree, policy, &why, DrivingSlack(policy))) {
    throw std::invalid_argument(
        fmt::format("Simulator: the policy cannot be driven: {}", why.substr(0, why.find('\n'))));
  }
}

// A decision node's program: the finishers' payouts, one survival test per alive robot, and the
// table from survivor bits to child.
void CompileDecisionNode(internal::SimulationProgram& p, const Scenario& scenario,
                         const BeliefTree& tree, const BeliefNode& node,
                         const std::vector<int>& alive,
                         const std::vector<Eigen::Vector2d>& positions) {
  internal::SimulationProgram::Node& out = p.nodes[node.id];
  const int j = node.checkpoint;
  if (alive.size() > 30) {
    throw std::invalid_argument(fmt::format(
        "Simulator: node {} has {} alive robots; at most 30 are supported", node.id, alive.size()));
  }
  // A finisher's reward counts iff it survives the interval, to report at tau_{j+1}.
  for (std::size_t r = 0; r < alive.size(); ++r) {
    const int d = tree.FinishDestination(node.id, alive[r]);
    if (d < 0) continue;
    const internal::Drive drive = internal::DriveTo(scenario, alive[r], j, positions[r], d);
    p.payouts.push_back({p.MakeTest(alive[r], j + 1), drive.reward});
  }
  out.tests_begin = static_cast<int>(p.tests.size());
  out.tests_count = static_cast<int>(alive.size());
  for (int i : alive) p.tests.push_back(p.MakeTest(i, j + 1));
  // Survivor bits -> child, from the children's own knowledge states.
  out.children_begin = static_cast<int>(p.children.size());
  const std::size_t table = std::size_t{1} << alive.size();
  p.children.resize(p.children.size() + table, -1);
  for (int c = node.first_child; c < node.first_child + node.num_children; ++c) {
    const BeliefNode& child = tree.node(c);
    const RobotSet survivors = child.alive | (child.finished & ~node.finished);
    unsigned bits = 0;
    for (std::size_t r = 0; r < alive.size(); ++r) {
      bits |= static_cast<unsigned>(Contains(survivors, alive[r])) << r;
    }
    int& slot = p.children[out.children_begin + bits];
    if (slot >= 0 || (survivors & ~node.alive) != 0) {
      throw std::invalid_argument(
          fmt::format("Simulator: tree node {} has inconsistent children", node.id));
    }
    slot = c;
  }
  for (std::size_t b = 0; b < table; ++b) {
    if (p.children[out.children_begin + b] < 0) {
      throw std::invalid_argument(fmt::format(
          "Simulator: tree node {} lacks the child for survivor pattern {}", node.id, b));
    }
  }
}

// An outcome node's program: the payouts of its survivors' final routes (the policy's, or the
// leaf rules').
void CompileOutcomeNode(internal::SimulationProgram& p, const Scenario& scenario,
                        const BeliefTree& tree, const Policy& policy, const BeliefNode& node, int o,
                        const std::vector<int>& alive,
                        const std::vector<Eigen::Vector2d>& positions) {
  const int n = scenario.num_robots();
  const int m = scenario.num_destinations();
  const int j = node.checkpoint;
  if (o < 0) {
    throw std::invalid_argument(
        fmt::format("Simulator: tree node {} has survivors but is not an outcome", node.id));
  }
  const DestinationSet open = tree.OpenDestinations(node.id);
  std::vector<int> destination(alive.size(), -1);
  if (!policy.routes.empty()) {
    DestinationSet used = 0;
    for (std::size_t r = 0; r < alive.size(); ++r) {
      const int d = policy.routes[static_cast<std::size_t>(o) * n + alive[r]];
      if (d < 0) continue;
      if (d >= m || !Contains(open, d) || Contains(used, d)) {
        throw std::invalid_argument(fmt::format(
            "Simulator: policy.routes[{}] = {} at outcome node {}: the destination must be "
            "open there and taken by one robot only",
            static_cast<std::size_t>(o) * n + alive[r], d, node.id));
      }
      used |= DestinationSet{1} << d;
      destination[r] = d;
    }
  } else if (alive.size() == 1) {
    destination[0] = internal::BestLoneDestination(scenario, alive[0], j, positions[0], open);
  } else {
    destination = internal::BestAssignment(scenario, j, alive, positions, open);
  }
  for (std::size_t r = 0; r < alive.size(); ++r) {
    if (destination[r] < 0) continue;
    const internal::Drive drive =
        internal::DriveTo(scenario, alive[r], j, positions[r], destination[r]);
    p.payouts.push_back({p.MakeTest(alive[r], drive.report), drive.reward});
  }
}

}  // namespace

Simulator::Simulator(const Scenario& scenario, const BeliefTree& tree, const Policy& policy) {
  CheckSimulatorInput(scenario, tree, policy);
  const int n = scenario.num_robots();
  const int k = scenario.num_checkpoints();
  auto program = std::make_shared<internal::SimulationProgram>();
  internal::SimulationProgram& p = *program;
  p.num_robots = n;
  p.num_checkpoints = k;
  for (int c = 0; c <= k; ++c) p.checkpoint_times.push_back(scenario.CheckpointTime(c));
  for (int i = 0; i < n; ++i) p.failure_rates.push_back(scenario.robots[i].failure_rate);

  std::vector<int> outcome_index(tree.num_nodes(), -1);
  for (std::size_t o = 0; o < tree.outcome_nodes().size(); ++o) {
    outcome_index[tree.outcome_nodes()[o]] = static_cast<int>(o);
  }
  p.nodes.resize(tree.num_nodes());
  std::vector<int> alive;
  std::vector<Eigen::Vector2d> positions;
  for (const BeliefNode& node : tree.nodes()) {
    internal::SimulationProgram::Node& out = p.nodes[node.id];
    out.payouts_begin = static_cast<int>(p.payouts.size());
    alive.clear();
    positions.clear();
    for (int i = 0; i < n; ++i) {
      if (!Contains(node.alive, i)) continue;
      alive.push_back(i);
      positions.push_back(PositionAt(scenario, tree, policy, node.id, i));
    }
    if (node.kind == NodeKind::kDecision) {
      CompileDecisionNode(p, scenario, tree, node, alive, positions);
    } else if (!alive.empty()) {
      CompileOutcomeNode(p, scenario, tree, policy, node, outcome_index[node.id], alive, positions);
    }
    out.payouts_count = static_cast<int>(p.payouts.size()) - out.payouts_begin;
  }
  program_ = std::move(program);
}

double Simulator::Trial(std::uint64_t seed, std::int64_t trial) const {
  const internal::SimulationProgram& p = *program_;
  const std::uint64_t key = internal::StreamKey(seed);
  std::uint64_t draw[32];
  for (int i = 0; i < p.num_robots; ++i) draw[i] = internal::Draw(key, trial, p.num_robots, i);
  return p.Walk([&](const internal::SimulationProgram::Test& test) {
    return draw[test.robot] < test.threshold;
  });
}

std::vector<double> Simulator::FailureTimes(std::uint64_t seed, std::int64_t trial) const {
  const internal::SimulationProgram& p = *program_;
  return internal::TrialFailureTimes(p.failure_rates, p.checkpoint_times.back(), seed, trial);
}

namespace internal {

std::uint64_t TrialDraw(std::uint64_t seed, std::int64_t trial, int num_robots, int robot) {
  return Draw(StreamKey(seed), trial, num_robots, robot);
}

std::uint64_t SurvivalThreshold(const FailureRate& failure_rate, double time) {
  const double survival = failure_rate.Survival(0.0, time);
  return static_cast<std::uint64_t>(std::ldexp(std::clamp(survival, 0.0, 1.0), 63));
}

std::vector<double> TrialFailureTimes(std::span<const FailureRate> failure_rates, double last,
                                      std::uint64_t seed, std::int64_t trial) {
  const std::uint64_t key = StreamKey(seed);
  const int n = static_cast<int>(failure_rates.size());
  std::vector<double> times(n, std::numeric_limits<double>::infinity());
  for (int i = 0; i < n; ++i) {
    // The draw's midpoint in (0, 1): T > tau iff u < exp(-Lambda(tau)), as in Trial, so
    // T = Lambda^-1(-ln u) (for a constant rate -ln(u) / lambda; never for a zero rate).
    const double u = std::ldexp(static_cast<double>(Draw(key, trial, n, i)) + 0.5, -63);
    const double t = failure_rates[i].TimeAtHazard(-std::log(u));
    if (t <= last) times[i] = t;
  }
  return times;
}

}  // namespace internal

double Simulator::Reward(std::span<const double> failure_times) const {
  const internal::SimulationProgram& p = *program_;
  if (static_cast<int>(failure_times.size()) != p.num_robots) {
    throw std::invalid_argument(
        fmt::format("Simulator::Reward: {} failure times given for {} robots", failure_times.size(),
                    p.num_robots));
  }
  for (std::size_t i = 0; i < failure_times.size(); ++i) {
    if (std::isnan(failure_times[i])) {
      throw std::invalid_argument(fmt::format("Simulator::Reward: failure_times[{}] is NaN", i));
    }
  }
  return p.Walk([&](const internal::SimulationProgram::Test& test) {
    return test.checkpoint == 0 || failure_times[test.robot] > p.checkpoint_times[test.checkpoint];
  });
}

SimulationSummary SummariseRewards(std::span<const double> rewards,
                                   const Simulator::Options& options) {
  const auto trials = static_cast<std::int64_t>(rewards.size());
  SimulationSummary summary;
  summary.trials = trials;
  summary.requested_trials = trials;
  summary.seed = options.seed;
  if (trials == 0) {  // a run stopped before its first trial ended
    const double undefined = std::numeric_limits<double>::quiet_NaN();
    summary.mean = summary.standard_deviation = summary.standard_error = undefined;
    summary.ci95 = {undefined, undefined};
    summary.message = "no trials";
    return summary;
  }
  const std::vector<std::int64_t> points =
      internal::LogSpacedPoints(trials, options.running_average_points);
  double sum = 0.0;
  std::size_t q = 0;
  for (std::int64_t t = 0; t < trials; ++t) {
    sum += rewards[t];
    for (; q < points.size() && points[q] == t + 1; ++q) {
      summary.running_average.push_back({t + 1, sum / static_cast<double>(t + 1)});
    }
  }
  const double count = static_cast<double>(trials);
  summary.mean = sum / count;
  double squares = 0.0;  // two passes: no cancellation
  for (double reward : rewards) squares += (reward - summary.mean) * (reward - summary.mean);
  internal::SetSpread(summary, count, trials > 1 ? squares / (count - 1.0) : 0.0);
  summary.termination = SimulationTermination::kCompleted;
  summary.message = fmt::format("{} trials replayed", trials);
  return summary;
}

Simulator::Summary Simulator::Replay(std::span<const std::vector<double>> failure_times,
                                     const Options& options) const {
  const auto start = internal::Clock::now();
  if (failure_times.empty()) throw std::invalid_argument("Simulator::Replay: no trials");
  std::vector<double> rewards;
  rewards.reserve(failure_times.size());
  for (const std::vector<double>& times : failure_times) rewards.push_back(Reward(times));
  Simulator::Options summary_options = options;
  summary_options.seed = 0;
  Summary summary = SummariseRewards(rewards, summary_options);
  summary.num_threads = 1;
  summary.seconds = internal::SecondsSince(start);
  summary.trials_per_second =
      summary.seconds > 0.0 ? static_cast<double>(summary.trials) / summary.seconds : 0.0;
  return summary;
}

namespace internal {
namespace {

// Run adds trials up in blocks whose size depends on the trial count only, never on the threads
// or on how the blocks are shared out: each block's sums, combined in block order, give the
// same bits however the blocks were run.
std::int64_t BlockSize(std::int64_t trials) {
  return std::max<std::int64_t>(4096, (trials + 65535) / 65536);
}

// Sums are of (reward - shift), shift a pilot estimate of the mean (the first 256 trials), so
// that the variance from sums of squares does not cancel catastrophically.
double PilotShift(const Simulator& simulator, std::uint64_t seed, std::int64_t trials) {
  double shift = 0.0;
  const std::int64_t pilot = std::min<std::int64_t>(trials, 256);
  for (std::int64_t t = 0; t < pilot; ++t) shift += simulator.Trial(seed, t);
  return shift / static_cast<double>(pilot);
}

// Runs whole blocks of one run: the block's (sum, squares) of (reward - shift) and, at every
// running-average point inside it, the block-local sum so far (partial[q] for point q).
struct BlockRunner {
  const SimulationProgram& p;
  std::uint64_t key;
  double shift;
  std::int64_t trials;
  std::int64_t block_size;
  const std::vector<std::int64_t>& points;

  void RunTrials(std::int64_t begin, std::int64_t end, double& sum, double& squares) const {
    const int n = p.num_robots;
    std::uint64_t draw[32];
    for (std::int64_t t = begin; t < end; ++t) {
      for (int i = 0; i < n; ++i) draw[i] = Draw(key, t, n, i);
      const double x = p.Walk([&](const SimulationProgram::Test& test) {
        return draw[test.robot] < test.threshold;
      }) - shift;
      sum += x;
      squares += x * x;
    }
  }
  std::int64_t BlockEnd(std::int64_t b) const { return std::min(trials, (b + 1) * block_size); }
  void RunBlock(std::int64_t b, double& sum, double& squares, std::vector<double>& partial) const {
    const std::int64_t begin = b * block_size;
    const std::int64_t end = BlockEnd(b);
    sum = 0.0;
    squares = 0.0;
    std::int64_t at = begin;
    auto q = std::upper_bound(points.begin(), points.end(), begin);
    for (; q != points.end() && *q <= end; ++q) {
      RunTrials(at, *q, sum, squares);
      at = *q;
      partial[q - points.begin()] = sum;
    }
    RunTrials(at, end, sum, squares);
  }
};

// The summary of the first `leading` blocks (every trial when leading == number of blocks),
// from the blocks' sums combined in block order. Timing and message are the caller's.
Simulator::Summary Summarise(const Simulator::Options& options, double shift,
                             std::int64_t block_size, std::int64_t leading,
                             std::span<const double> sums,
                             std::span<const double> squares_of_blocks,
                             const std::vector<std::int64_t>& points,
                             const std::vector<double>& partial) {
  const std::int64_t trials = options.trials;
  const std::int64_t ran = std::min(trials, leading * block_size);
  Simulator::Summary summary;
  summary.requested_trials = trials;
  summary.trials = ran;
  summary.seed = options.seed;
  double sum = 0.0, squares = 0.0;
  std::size_t q = 0;
  for (std::int64_t b = 0; b < leading; ++b) {
    const std::int64_t end = std::min(trials, (b + 1) * block_size);
    for (; q < points.size() && points[q] <= end; ++q) {
      summary.running_average.push_back(
          {points[q], shift + (sum + partial[q]) / static_cast<double>(points[q])});
    }
    sum += sums[b];
    squares += squares_of_blocks[b];
  }
  const double count = static_cast<double>(ran);
  summary.mean = shift + sum / count;
  SetSpread(summary, count,
            ran > 1 ? std::max(0.0, (squares - sum * sum / count) / (count - 1.0)) : 0.0);
  if (options.running_average_points > 0 &&
      (summary.running_average.empty() || summary.running_average.back().trial != ran)) {
    summary.running_average.push_back({ran, summary.mean});
  }
  return summary;
}

void CheckOptions(const Simulator::Options& options) {
  if (std::string why; !options.IsValid(&why)) {
    throw std::invalid_argument(fmt::format("Simulator::Options: {}", why));
  }
}

}  // namespace

std::string RunMessage(SimulationTermination termination, double max_seconds, std::int64_t ran,
                       std::int64_t trials, int threads) {
  switch (termination) {
    case SimulationTermination::kCompleted:
      return fmt::format("{} trials on {} threads", ran, threads);
    case SimulationTermination::kTimeLimit:
      if (max_seconds == 0.0)  // the caller's stop condition's deadline
        return fmt::format("stopped at the deadline after {} of {} trials", ran, trials);
      return fmt::format("stopped at the time limit of {} s after {} of {} trials", max_seconds,
                         ran, trials);
    case SimulationTermination::kCancelled:
      return fmt::format("cancelled after {} of {} trials", ran, trials);
  }
  return "";
}

// How a run the caller's stop condition ended (kNone: it did not) is reported.
SimulationTermination TerminationOf(StopCondition::Reason reason) {
  switch (reason) {
    case StopCondition::Reason::kDeadline:
      return SimulationTermination::kTimeLimit;
    case StopCondition::Reason::kCancelled:
      return SimulationTermination::kCancelled;
    case StopCondition::Reason::kNone:
      break;
  }
  return SimulationTermination::kCompleted;
}

namespace {

// Worker threads of a run: `requested` (0: every hardware thread), never more than its blocks.
int WorkerThreads(int requested, std::int64_t num_blocks) {
  const int threads = requested > 0
                          ? requested
                          : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  return static_cast<int>(std::min<std::int64_t>(threads, num_blocks));
}

// Runs run_block(b) for every b in [0, num_blocks) on `threads` workers, blocks claimed in
// order; this thread meanwhile watches the time limit and the progress callback, and the
// workers check the caller's stop before each block (a block is a few milliseconds, the
// watcher's round 100 ms). run_block returns the trials it ran. done[b] marks the blocks that
// ran: block 0 always does, so that a stopped run still has trials; a block claimed after a
// stop is dropped.
SimulationTermination RunBlocks(std::int64_t num_blocks, int threads,
                                const Simulator::Options& options, const StopCondition& caller,
                                Clock::time_point start,
                                const std::function<std::int64_t(std::int64_t)>& run_block,
                                std::vector<char>& done) {
  done.assign(static_cast<std::size_t>(num_blocks), 0);
  std::atomic<std::int64_t> next_block{0};
  std::atomic<std::int64_t> trials_done{0};
  std::atomic<bool> stop{false};
  // The first stop the workers saw from the caller's condition (a StopCondition::Reason).
  std::atomic<int> stopped_by{static_cast<int>(StopCondition::Reason::kNone)};
  std::atomic<int> workers_left{threads};
  std::mutex mutex;
  std::condition_variable finished;

  auto worker = [&]() {
    for (;;) {
      const std::int64_t b = next_block.fetch_add(1, std::memory_order_relaxed);
      if (b >= num_blocks || (b > 0 && stop.load(std::memory_order_relaxed))) break;
      if (b > 0) {
        if (const StopCondition::Reason reason = caller.Check();
            reason != StopCondition::Reason::kNone) {
          int none = static_cast<int>(StopCondition::Reason::kNone);
          stopped_by.compare_exchange_strong(none, static_cast<int>(reason));
          stop = true;
          break;
        }
      }
      const std::int64_t ran = run_block(b);
      done[b] = 1;
      trials_done.fetch_add(ran, std::memory_order_relaxed);
    }
    if (workers_left.fetch_sub(1) == 1) {
      const std::lock_guard<std::mutex> lock(mutex);
      finished.notify_all();
    }
  };

  SimulationTermination termination = SimulationTermination::kCompleted;
  std::exception_ptr callback_error;
  {
    std::vector<std::jthread> pool;
    pool.reserve(threads);
    for (int t = 0; t < threads; ++t) pool.emplace_back(worker);
    std::unique_lock<std::mutex> lock(mutex);
    while (workers_left.load() > 0) {
      finished.wait_for(lock, std::chrono::milliseconds(100));
      if (workers_left.load() == 0 || stop.load()) continue;
      if (options.max_seconds > 0.0 && SecondsSince(start) > options.max_seconds) {
        termination = SimulationTermination::kTimeLimit;
        stop = true;
      } else if (options.progress) {
        lock.unlock();
        bool go_on = false;
        try {
          go_on = options.progress(trials_done.load(), options.trials);
        } catch (...) {
          // Stop the workers first: the pool's destructor waits for them.
          callback_error = std::current_exception();
        }
        lock.lock();
        if (!go_on) {
          termination = SimulationTermination::kCancelled;
          stop = true;
        }
      }
    }
  }  // joins
  if (callback_error) std::rethrow_exception(callback_error);
  // The caller's stop when it came first (the watcher did not stop the run itself).
  if (termination == SimulationTermination::kCompleted) {
    termination = TerminationOf(static_cast<StopCondition::Reason>(stopped_by.load()));
  }
  return termination;
}

}  // namespace
}  // namespace internal

Simulator::Summary Simulator::Run(const Options& options, const StopCondition& stop) const {
  const auto start = internal::Clock::now();
  internal::CheckOptions(options);
  const std::int64_t trials = options.trials;
  const std::int64_t block_size = internal::BlockSize(trials);
  const std::int64_t num_blocks = NumBlocks(trials);
  const int threads = internal::WorkerThreads(options.num_threads, num_blocks);

  const double shift = internal::PilotShift(*this, options.seed, trials);
  const std::vector<std::int64_t> points =
      internal::LogSpacedPoints(trials, options.running_average_points);
  const internal::BlockRunner runner{
      *program_, internal::StreamKey(options.seed), shift, trials, block_size, points};
  std::vector<double> sums(static_cast<std::size_t>(num_blocks), 0.0);
  std::vector<double> squares(static_cast<std::size_t>(num_blocks), 0.0);
  // partial[q]: block-local sum up to running-average point q, inside the block holding it.
  std::vector<double> partial(points.size(), 0.0);
  std::vector<char> done;
  SimulationTermination termination = internal::RunBlocks(
      num_blocks, threads, options, stop, start,
      [&](std::int64_t b) {
        runner.RunBlock(b, sums[b], squares[b], partial);
        return runner.BlockEnd(b) - b * block_size;
      },
      done);

  std::int64_t leading = 0;
  while (leading < num_blocks && done[leading]) ++leading;
  Summary summary =
      internal::Summarise(options, shift, block_size, leading, sums, squares, points, partial);
  const std::int64_t ran = summary.trials;
  if (ran == trials) termination = SimulationTermination::kCompleted;
  summary.termination = termination;
  summary.num_threads = threads;
  summary.seconds = internal::SecondsSince(start);
  summary.trials_per_second =
      summary.seconds > 0.0 ? static_cast<double>(ran) / summary.seconds : 0.0;
  summary.message = internal::RunMessage(termination, options.max_seconds, ran, trials, threads);
  return summary;
}

std::int64_t Simulator::NumBlocks(std::int64_t trials) {
  const std::int64_t block_size = internal::BlockSize(trials);
  return (trials + block_size - 1) / block_size;
}

Simulator::Share Simulator::RunShare(const Options& options, std::int64_t first_block,
                                     std::int64_t end_block) const {
  internal::CheckOptions(options);
  const std::int64_t num_blocks = NumBlocks(options.trials);
  if (first_block < 0 || first_block >= end_block || end_block > num_blocks) {
    throw std::invalid_argument(
        fmt::format("Simulator::RunShare: blocks [{}, {}) are not a non-empty range of the {} "
                    "blocks of {} trials",
                    first_block, end_block, num_blocks, options.trials));
  }
  const std::vector<std::int64_t> points =
      internal::LogSpacedPoints(options.trials, options.running_average_points);
  Share share;
  share.first_block = first_block;
  share.shift = internal::PilotShift(*this, options.seed, options.trials);
  const internal::BlockRunner runner{
      *program_,      internal::StreamKey(options.seed),   share.shift,
      options.trials, internal::BlockSize(options.trials), points};
  std::vector<double> partial(points.size(), 0.0);
  for (std::int64_t b = first_block; b < end_block; ++b) {
    double sum = 0.0, squares = 0.0;
    runner.RunBlock(b, sum, squares, partial);
    share.sums.push_back(sum);
    share.squares.push_back(squares);
  }
  const std::int64_t begin = first_block * runner.block_size;
  const std::int64_t end = runner.BlockEnd(end_block - 1);
  for (std::size_t q = 0; q < points.size(); ++q) {
    if (points[q] > begin && points[q] <= end) share.partials.push_back(partial[q]);
  }
  return share;
}

Simulator::Summary Simulator::Combine(const Options& options, const std::vector<Share>& shares) {
  internal::CheckOptions(options);
  const std::int64_t trials = options.trials;
  const std::int64_t block_size = internal::BlockSize(trials);
  const std::int64_t num_blocks = NumBlocks(trials);
  const std::vector<std::int64_t> points =
      internal::LogSpacedPoints(trials, options.running_average_points);
  std::vector<double> sums(static_cast<std::size_t>(num_blocks), 0.0);
  std::vector<double> squares(static_cast<std::size_t>(num_blocks), 0.0);
  std::vector<char> covered(static_cast<std::size_t>(num_blocks), 0);
  std::vector<double> partial(points.size(), 0.0);
  double shift = 0.0;
  for (std::size_t s = 0; s < shares.size(); ++s) {
    const Share& share = shares[s];
    const auto count = static_cast<std::int64_t>(share.sums.size());
    if (share.first_block < 0 || count == 0 || share.first_block + count > num_blocks ||
        share.squares.size() != share.sums.size() || (s > 0 && share.shift != shift)) {
      throw std::invalid_argument(fmt::format(
          "Simulator::Combine: share {} (blocks from {}, {} sums) is not a share of this run of {} "
          "trials ({} blocks)",
          s, share.first_block, count, trials, num_blocks));
    }
    shift = share.shift;
    for (std::int64_t i = 0; i < count; ++i) {
      const std::int64_t b = share.first_block + i;
      if (covered[b]) {
        throw std::invalid_argument(
            fmt::format("Simulator::Combine: block {} is in two shares", b));
      }
      covered[b] = 1;
      sums[b] = share.sums[i];
      squares[b] = share.squares[i];
    }
    const std::int64_t begin = share.first_block * block_size;
    const std::int64_t end = std::min(trials, (share.first_block + count) * block_size);
    std::size_t next = 0;
    for (std::size_t q = 0; q < points.size(); ++q) {
      if (points[q] <= begin || points[q] > end) continue;
      if (next >= share.partials.size()) {
        throw std::invalid_argument(fmt::format(
            "Simulator::Combine: share {} has {} running-average sums, fewer than its points", s,
            share.partials.size()));
      }
      partial[q] = share.partials[next++];
    }
  }
  for (std::int64_t b = 0; b < num_blocks; ++b) {
    if (!covered[b]) {
      throw std::invalid_argument(
          fmt::format("Simulator::Combine: block {} of {} is in no share", b, num_blocks));
    }
  }
  Summary summary =
      internal::Summarise(options, shift, block_size, num_blocks, sums, squares, points, partial);
  summary.termination = SimulationTermination::kCompleted;
  summary.message = fmt::format("{} trials in {} shares", trials, shares.size());
  return summary;
}

Simulator::Summary Simulator::SummariseAsRun(const Options& options,
                                             std::span<const double> rewards) {
  internal::CheckOptions(options);
  const std::int64_t trials = options.trials;
  if (static_cast<std::int64_t>(rewards.size()) != trials) {
    throw std::invalid_argument(fmt::format(
        "Simulator::SummariseAsRun: {} rewards for a run of {} trials", rewards.size(), trials));
  }
  const std::int64_t block_size = internal::BlockSize(trials);
  const std::int64_t num_blocks = NumBlocks(trials);
  const std::vector<std::int64_t> points =
      internal::LogSpacedPoints(trials, options.running_average_points);
  // As PilotShift and BlockRunner add them.
  double shift = 0.0;
  const std::int64_t pilot = std::min<std::int64_t>(trials, 256);
  for (std::int64_t t = 0; t < pilot; ++t) shift += rewards[t];
  shift /= static_cast<double>(pilot);
  std::vector<double> sums(static_cast<std::size_t>(num_blocks), 0.0);
  std::vector<double> squares(static_cast<std::size_t>(num_blocks), 0.0);
  std::vector<double> partial(points.size(), 0.0);
  for (std::int64_t b = 0; b < num_blocks; ++b) {
    const std::int64_t begin = b * block_size;
    const std::int64_t end = std::min(trials, (b + 1) * block_size);
    double sum = 0.0, square = 0.0;
    auto add = [&](std::int64_t from, std::int64_t to) {
      for (std::int64_t t = from; t < to; ++t) {
        const double x = rewards[t] - shift;
        sum += x;
        square += x * x;
      }
    };
    std::int64_t at = begin;
    auto q = std::upper_bound(points.begin(), points.end(), begin);
    for (; q != points.end() && *q <= end; ++q) {
      add(at, *q);
      at = *q;
      partial[q - points.begin()] = sum;
    }
    add(at, end);
    sums[b] = sum;
    squares[b] = square;
  }
  Summary summary =
      internal::Summarise(options, shift, block_size, num_blocks, sums, squares, points, partial);
  summary.termination = SimulationTermination::kCompleted;
  return summary;
}

SimulationSummary Simulate(const Scenario& scenario, const BeliefTree& tree, const Policy& policy,
                           const Simulator::Options& options) {
  return Simulator(scenario, tree, policy).Run(options);
}

}  // namespace hedge

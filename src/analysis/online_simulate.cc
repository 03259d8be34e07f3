#include "hedge/online_simulate.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <exception>
#include <functional>
#include <iterator>
#include <limits>
#include <mutex>
#include <shared_mutex>
#include <stdexcept>
#include <thread>
#include <unordered_map>

#include <fmt/format.h>

#include "analysis/trial_draws.h"
#include "model/leaf_rules.h"
#include "model/state_key.h"
#include "model/scenario_rules.h"

namespace hedge {
namespace internal {

// Thrown out of a trial whose decision `cut` stopped: its orders may not be the policy's, so the
// trial is dropped rather than counted.
struct TrialCut {};

struct OnlineProgram {
  Scenario scenario;
  const MissionPolicy* policy = nullptr;
  OnlineSimulator::Options options;
  int n = 0;
  int k = 0;
  std::vector<double> tau;                // tau_0 = 0, ..., tau_k
  std::vector<FailureRate> rates;         // per robot
  std::vector<std::uint64_t> thresholds;  // [robot * (k + 1) + checkpoint]

  // Decisions by state (the policy is deterministic, so memory never changes a number).
  mutable std::shared_mutex cache_mutex;
  mutable std::unordered_map<std::string, std::shared_ptr<const Orders>> cache;
  mutable std::atomic<std::int64_t> calls{0};

  std::uint64_t Threshold(int robot, int checkpoint) const {
    return thresholds[static_cast<std::size_t>(robot) * (k + 1) + checkpoint];
  }

  // The policy's orders at `state`, from memory when it has them; throws TrialCut when `cut`
  // fired during the decision (which is then not remembered).
  std::shared_ptr<const Orders> Decide(const MissionState& state, const StopCondition& cut) const {
    const auto ask = [&] {
      ++calls;
      auto orders = std::make_shared<const Orders>(policy->Next(state, cut));
      if (cut.ShouldStop()) throw TrialCut{};
      return orders;
    };
    if (options.max_cached_decisions == 0) return ask();
    std::string key = MissionStateKey(state);
    {
      const std::shared_lock lock(cache_mutex);
      const auto found = cache.find(key);
      if (found != cache.end()) return found->second;
    }
    auto orders = ask();
    const std::unique_lock lock(cache_mutex);
    if (static_cast<std::int64_t>(cache.size()) < options.max_cached_decisions) {
      cache.emplace(std::move(key), orders);
    }
    return orders;
  }

  // A policy's order the model does not allow: the trial, checkpoint and robot named.
  [[noreturn]] void Refuse(std::int64_t trial, int j, int robot, const std::string& what) const {
    throw std::invalid_argument(
        fmt::format("online simulation, trial {}, checkpoint {}: the policy's order for {} {}",
                    trial, j, scenario.robots[robot].name, what));
  }

  // Runs one trial: alive(robot, checkpoint) says whether the robot is alive at tau_checkpoint;
  // failure_time(robot) (only called when tracing) when it fails, for which arrivals happened.
  // Throws TrialCut once `cut` stops a decision.
  template <typename Alive, typename FailureTime>
  double RunTrial(std::int64_t trial, const Alive& alive, const FailureTime& failure_time,
                  TrialTrace* trace, const StopCondition& cut) const;

  double Sampled(std::uint64_t seed, std::int64_t trial, TrialTrace* trace,
                 const StopCondition& cut = {}) const {
    std::vector<std::uint64_t> draw(n);
    for (int i = 0; i < n; ++i) draw[i] = TrialDraw(seed, trial, n, i);
    std::vector<double> times;
    if (trace != nullptr) times = TrialFailureTimes(rates, tau.back(), seed, trial);
    return RunTrial(
        trial, [&](int robot, int c) { return draw[robot] < Threshold(robot, c); },
        [&](int robot) { return times[robot]; }, trace, cut);
  }

  double Given(std::span<const double> times, std::int64_t trial, TrialTrace* trace,
               const StopCondition& cut = {}) const {
    if (static_cast<int>(times.size()) != n) {
      throw std::invalid_argument(
          fmt::format("OnlineSimulator: {} failure times given for {} robots", times.size(), n));
    }
    for (std::size_t i = 0; i < times.size(); ++i) {
      if (std::isnan(times[i])) {
        throw std::invalid_argument(fmt::format("OnlineSimulator: failure_times[{}] is NaN", i));
      }
    }
    // As Simulator::Reward: alive at tau_c iff it fails after it (everyone is alive at 0).
    return RunTrial(
        trial, [&](int robot, int c) { return c == 0 || times[robot] > tau[c]; },
        [&](int robot) { return times[robot]; }, trace, cut);
  }

  // The traces of Sampled and Given.
  TrialTrace SampledTrace(std::uint64_t seed, std::int64_t trial, const StopCondition& cut) const {
    TrialTrace trace;
    Sampled(seed, trial, &trace, cut);
    return trace;
  }
  TrialTrace GivenTrace(std::span<const double> times, std::int64_t trial,
                        const StopCondition& cut) const {
    TrialTrace trace;
    Given(times, trial, &trace, cut);
    return trace;
  }
};

// One trial of OnlineProgram::RunTrial: the team's knowledge between checkpoints, and what each
// robot does with its order for one interval (docs/model.md, "Reward").
template <typename Alive, typename FailureTime>
class Trial {
 public:
  Trial(const OnlineProgram& program, std::int64_t trial, const Alive& alive,
        const FailureTime& failure_time, TrialTrace* trace, const StopCondition& cut)
      : p_(program),
        s_(program.scenario),
        trial_(trial),
        alive_(alive),
        failure_time_(failure_time),
        trace_(trace),
        cut_(cut),
        state_(InitialState(program.scenario)),
        route_(program.n),
        closed_(program.scenario.num_destinations(), 0),
        taken_(program.scenario.num_destinations(), 0) {}

  double Run() {
    if (trace_ != nullptr) trace_->trial = trial_;
    while (Deciding()) {
      const int j = state_.checkpoint;
      const bool final = OrdersAreFinal();
      const std::shared_ptr<const Orders> orders = p_.Decide(state_, cut_);
      if (static_cast<int>(orders->orders.size()) != p_.n) {
        throw std::invalid_argument(fmt::format(
            "online simulation, trial {}, checkpoint {}: the policy gave {} orders for {} robots",
            trial_, j, orders->orders.size(), p_.n));
      }
      RecordCheckpoint();
      MissionState next;
      next.checkpoint = j + 1;
      next.finished = state_.finished;
      next.positions = state_.positions;
      for (int r : state_.alive) {
        if (route_[r].destination >= 0) {
          KeepDriving(r, next);
        } else {
          Obey(r, orders->orders[r], final, next);
        }
      }
      if (j == p_.k) break;
      state_ = Reported(std::move(next));
    }
    if (trace_ != nullptr) trace_->reward = total_;
    return total_;
  }

 private:
  // A robot on a route fixed by a kDestination order (or a final finish): it drives on whatever
  // it learns.
  struct Route {
    int destination = -1;
    int from_checkpoint = 0;
    Eigen::Vector2d from = Eigen::Vector2d::Zero();
    Drive drive;
  };

  // Whether some alive robot still takes orders (the others are on fixed routes).
  bool Deciding() const {
    for (int r : state_.alive) {
      if (route_[r].destination < 0) return true;
    }
    return false;
  }

  // docs/model.md: the orders are final at tau_k, for a lone survivor, and when nothing is
  // open; otherwise they last one interval.
  bool OrdersAreFinal() const {
    int num_open = 0;
    for (char closed : closed_) num_open += !closed;
    return state_.checkpoint == p_.k || state_.alive.size() == 1 || num_open == 0;
  }

  double Interval() const {
    const int j = state_.checkpoint;
    return j < p_.k ? p_.tau[j + 1] - p_.tau[j] : 0.0;
  }

  bool BeyondReach(double distance, double reach) const {
    return distance > reach + p_.options.reach_tolerance * std::max(1.0, reach);
  }

  // Where a robot driving straight from `from` to `to` is after covering `covered`.
  static Eigen::Vector2d Along(const Eigen::Vector2d& from, const Eigen::Vector2d& to,
                               double covered) {
    const double distance = (to - from).norm();
    return covered >= distance ? to : Eigen::Vector2d(from + (to - from) * (covered / distance));
  }

  void RecordCheckpoint() {
    if (trace_ == nullptr) return;
    TrialTrace::Checkpoint& c = trace_->checkpoints.emplace_back();
    c.checkpoint = state_.checkpoint;
    c.time = p_.tau[state_.checkpoint];
    for (int r : state_.alive) c.positions.emplace_back(r, state_.positions[r]);
  }

  void Record(int robot, int destination, const Drive& drive, int report, bool counted) {
    if (trace_ == nullptr || !(failure_time_(robot) > drive.arrival)) return;
    trace_->completions.push_back(
        {robot, destination, drive.arrival, p_.tau[report], counted, drive.reward});
  }

  // Robot r's finish at d is reported at tau_{j+1}: d closes from then on.
  void Report(int r, int d, MissionState& next) {
    next.finished.emplace_back(r, d);
    reported_.push_back(d);
  }

  // On its fixed route: reports at drive.report, or is still on the way at tau_{j+1}.
  void KeepDriving(int r, MissionState& next) {
    const Route& on = route_[r];
    const int j = state_.checkpoint;
    if (j + 1 > p_.k || !alive_(r, j + 1)) return;
    if (on.drive.report == j + 1) {
      Report(r, on.destination, next);
      return;
    }
    const double covered = s_.robots[r].speed * (p_.tau[j + 1] - p_.tau[on.from_checkpoint]);
    next.positions[r] = Along(on.from, s_.destinations[on.destination].position, covered);
    next.alive.push_back(r);
  }

  void Obey(int r, const Order& order, bool final, MissionState& next) {
    const bool drives =
        order.kind == OrderKind::kDestination || (final && order.kind == OrderKind::kFinish);
    if (drives || order.kind == OrderKind::kFinish) {
      Head(r, order.destination, drives, next);
    } else if (order.kind == OrderKind::kWaypoint) {
      MoveTo(r, order.position, final, next);
    } else if (!final && alive_(r, state_.checkpoint + 1)) {
      // kIdle: it stays where it is (for good when the orders are final).
      next.alive.push_back(r);
    }
  }

  // A route to d (`drives`) or a finish there before tau_{j+1}.
  void Head(int r, int d, bool drives, MissionState& next) {
    const int j = state_.checkpoint;
    if (d < 0 || d >= s_.num_destinations()) {
      p_.Refuse(trial_, j, r, fmt::format("names destination {}", d));
    }
    if (closed_[d]) {
      p_.Refuse(trial_, j, r,
                fmt::format("sends it to {}, which is closed", s_.destinations[d].name));
    }
    if (taken_[d]) {
      p_.Refuse(trial_, j, r,
                fmt::format("sends it to {}, which another robot is ordered to",
                            s_.destinations[d].name));
    }
    taken_[d] = 1;
    const Eigen::Vector2d& at = state_.positions[r];
    const Drive drive = DriveTo(s_, r, j, at, d);
    if (drives) {
      // A final route (docs/model.md, Reward): counted iff alive at its report.
      const bool counted = alive_(r, drive.report);
      if (counted) total_ += drive.reward;
      Record(r, d, drive, drive.report, counted);
      route_[r] = {d, j, at, drive};
      // Still alive and unfinished at tau_{j+1} unless it reports there.
      if (j < p_.k && alive_(r, j + 1)) {
        if (drive.report == j + 1) {
          Report(r, d, next);
        } else {
          next.positions[r] =
              Along(at, s_.destinations[d].position, s_.robots[r].speed * Interval());
          next.alive.push_back(r);
        }
      }
      return;
    }
    // A finish before tau_{j+1}, reported there iff the robot lives to it.
    const double reach = s_.robots[r].speed * Interval();
    const double distance = (s_.destinations[d].position - at).norm();
    if (BeyondReach(distance, reach)) {
      p_.Refuse(trial_, j, r,
                fmt::format("finishes at {}, {:.9g} away, beyond its reach {:.9g} before tau_{}",
                            s_.destinations[d].name, distance, reach, j + 1));
    }
    const bool counted = alive_(r, j + 1);
    if (counted) {
      total_ += drive.reward;
      Report(r, d, next);
    }
    Record(r, d, drive, j + 1, counted);
  }

  void MoveTo(int r, const Eigen::Vector2d& position, bool final, MissionState& next) {
    const int j = state_.checkpoint;
    if (final) {
      p_.Refuse(trial_, j, r,
                "is a waypoint where the model fixes the routes (at tau_k, for a lone survivor, "
                "or with nothing open)");
    }
    const double reach = s_.robots[r].speed * Interval();
    const double distance = (position - state_.positions[r]).norm();
    if (!position.allFinite() || BeyondReach(distance, reach)) {
      p_.Refuse(trial_, j, r,
                fmt::format("is a waypoint ({:.9g}, {:.9g}), {:.9g} away, beyond its reach {:.9g}",
                            position.x(), position.y(), distance, reach));
    }
    if (alive_(r, j + 1)) {
      next.positions[r] = position;
      next.alive.push_back(r);
    }
  }

  // The knowledge state at tau_{j+1}. A finisher that died before reporting leaves its
  // destination open: only the reported ones close.
  MissionState Reported(MissionState next) {
    for (int d : reported_) closed_[d] = 1;
    reported_.clear();
    // Still taken: the destinations of routes whose robots are alive and on the way.
    std::fill(taken_.begin(), taken_.end(), 0);
    for (int r : next.alive) {
      if (route_[r].destination >= 0) taken_[route_[r].destination] = 1;
    }
    std::sort(next.alive.begin(), next.alive.end());
    std::sort(next.finished.begin(), next.finished.end());
    for (int d = 0; d < s_.num_destinations(); ++d) {
      if (closed_[d]) next.closed.push_back(d);
    }
    return next;
  }

  const OnlineProgram& p_;
  const Scenario& s_;
  const std::int64_t trial_;
  const Alive& alive_;
  const FailureTime& failure_time_;
  TrialTrace* const trace_;
  const StopCondition& cut_;
  MissionState state_;
  std::vector<Route> route_;
  std::vector<char> closed_;
  std::vector<char> taken_;    // targeted by a finish or a route in flight
  std::vector<int> reported_;  // destinations reported at tau_{j+1}, closed from then on
  double total_ = 0.0;
};

template <typename Alive, typename FailureTime>
double OnlineProgram::RunTrial(std::int64_t trial, const Alive& alive,
                               const FailureTime& failure_time, TrialTrace* trace,
                               const StopCondition& cut) const {
  return Trial<Alive, FailureTime>(*this, trial, alive, failure_time, trace, cut).Run();
}

namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

int ThreadCount(int requested, std::int64_t work) {
  const int threads = requested > 0
                          ? requested
                          : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  return static_cast<int>(std::clamp<std::int64_t>(work, 1, threads));
}

// reward(t, cut) for t in [first, end) on `threads` threads, trials claimed in order; stops
// claiming when keep_going(finished) turns false (asked by the caller's thread every tenth of a
// second) or a trial throws, and then cuts the trials in progress (`cut` fires; a cut trial
// throws TrialCut and is dropped), the first too: one online trial can take longer than the
// time a caller may wait (6 robots x 30 checkpoints: 13 s). Returns the number of leading
// trials done (all of them unless stopped; possibly none).
template <typename Reward, typename Result>
std::int64_t ParallelTrials(std::int64_t first, std::int64_t end, int threads, const Reward& reward,
                            std::vector<Result>& out,
                            const std::function<bool(std::int64_t done)>& keep_going) {
  const std::int64_t count = end - first;
  out.assign(static_cast<std::size_t>(count), Result{});
  std::vector<char> done(static_cast<std::size_t>(count), 0);
  std::atomic<std::int64_t> next{0};
  std::atomic<std::int64_t> finished{0};
  std::atomic<bool> stop{false};
  const CancellationToken cutting;
  const StopCondition cut = StopCondition{}.WithToken(cutting);
  const auto stop_all = [&] {
    stop = true;
    cutting.Cancel();
  };
  std::exception_ptr error;
  std::mutex error_mutex;
  auto worker = [&] {
    for (;;) {
      const std::int64_t i = next.fetch_add(1);
      if (i >= count || stop.load()) return;
      try {
        out[i] = reward(first + i, cut);
      } catch (const TrialCut&) {
        return;
      } catch (...) {
        const std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        stop_all();
        return;
      }
      done[i] = 1;
      finished.fetch_add(1);
    }
  };
  {
    std::vector<std::jthread> pool;
    for (int t = 0; t < threads; ++t) pool.emplace_back(worker);
    auto last_poll = Clock::now();
    while (finished.load() < count && !stop.load()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
      if (keep_going && Clock::now() - last_poll > std::chrono::milliseconds(100)) {
        last_poll = Clock::now();
        if (!stop.load() && !keep_going(finished.load())) stop_all();
      }
    }
  }
  if (error) std::rethrow_exception(error);
  std::int64_t leading = 0;
  while (leading < count && done[leading]) ++leading;
  return leading;
}

// make(t, cut) for t in [first, end), in order, while keep_going(finished) holds (ParallelTrials
// asks it every tenth of a second, and it is asked between chunks); stopped, the leading ones
// done (possibly none). *all (unless null) says whether every one was done. In growing chunks,
// so that memory follows the trials done, not the trials asked: 10^8 asked allocated 900 MB
// before the first trial, and 10^11 failed with std::bad_alloc.
template <typename Result, typename Make, typename KeepGoing>
std::vector<Result> LeadingTrialsWhile(std::int64_t first, std::int64_t end, int threads,
                                       const Make& make, const KeepGoing& keep_going,
                                       bool* all = nullptr) {
  constexpr std::int64_t kChunk = std::int64_t{1} << 16;  // the first chunk
  std::vector<Result> out;
  std::vector<Result> chunk;
  bool stopped = false;  // keep_going said no once: never asked again (a progress callback)
  const auto ask = [&](std::int64_t finished) {
    stopped = stopped || !keep_going(finished);
    return !stopped;
  };
  for (std::int64_t from = first; from < end && !stopped;) {
    const auto before = static_cast<std::int64_t>(out.size());
    if (from > first && !ask(before)) break;
    // Doubling: few chunks (each end waits for its slowest trial), at most twice the memory.
    const std::int64_t to = std::min(end, from + std::max(kChunk, before));
    const std::int64_t done =
        ParallelTrials(from, to, threads, make, chunk,
                       std::function<bool(std::int64_t)>(
                           [&](std::int64_t finished) { return ask(before + finished); }));
    out.reserve(static_cast<std::size_t>(to - first));
    out.insert(out.end(), std::make_move_iterator(chunk.begin()),
               std::make_move_iterator(chunk.begin() + done));
    if (done < to - from) break;
    from = to;
  }
  if (all) *all = static_cast<std::int64_t>(out.size()) == end - first;
  return out;
}

// LeadingTrialsWhile until `stop`; already stopped (as after a Ctrl-C during the plan), none,
// not a tenth of a second's.
template <typename Result, typename Make>
std::vector<Result> LeadingTrials(std::int64_t first, std::int64_t end, int threads,
                                  const Make& make, const StopCondition& stop) {
  if (stop.ShouldStop()) return {};
  return LeadingTrialsWhile<Result>(first, end, threads, make,
                                    [&](std::int64_t) { return !stop.ShouldStop(); });
}

// The rewards of a run (Run, Replay) of trials [0, trials): watched by the options' time limit
// and progress callback and by the caller's stop, the first to fire naming *termination.
// Stopped, the leading rewards done (possibly none).
template <typename Reward>
std::vector<double> RunRewards(std::int64_t trials, int threads, const Reward& reward,
                               const Simulator::Options& options, const StopCondition& stop,
                               SimulationTermination* termination) {
  const auto start = Clock::now();
  // Already stopped: none.
  if (const StopCondition::Reason reason = stop.Check(); reason != StopCondition::Reason::kNone) {
    *termination = TerminationOf(reason);
    return {};
  }
  bool all = false;
  std::vector<double> rewards = LeadingTrialsWhile<double>(
      0, trials, threads, reward,
      [&](std::int64_t finished) {
        if (options.max_seconds > 0.0 && SecondsSince(start) > options.max_seconds) {
          *termination = SimulationTermination::kTimeLimit;
        } else if (const StopCondition::Reason reason = stop.Check();
                   reason != StopCondition::Reason::kNone) {
          *termination = TerminationOf(reason);
        } else if (options.progress && !options.progress(finished, trials)) {
          *termination = SimulationTermination::kCancelled;
        } else {
          return true;
        }
        return false;
      },
      &all);
  if (all) *termination = SimulationTermination::kCompleted;  // a stop that came with the last
  return rewards;
}

// The summary of a stopped run's `rewards` (Run: `options`' seed; Replay: seed 0), the leading
// trials done of `requested` on `threads` threads (none when the stop came before the first
// ended: then the mean and the spread are NaN, undefined).
Simulator::Summary RunSummary(std::span<const double> rewards, const Simulator::Options& options,
                              std::int64_t requested, SimulationTermination termination,
                              int threads) {
  Simulator::Summary summary = SummariseRewards(rewards, options);
  summary.requested_trials = requested;
  summary.termination = termination;
  summary.message = RunMessage(termination, options.max_seconds,
                               static_cast<std::int64_t>(rewards.size()), requested, threads);
  return summary;
}

}  // namespace
}  // namespace internal

bool OnlineSimulator::Options::IsValid(std::string* why) const {
  auto fail = [why](std::string message) {
    if (why) *why = std::move(message);
    return false;
  };
  if (max_cached_decisions < 0) {
    return fail(fmt::format("max_cached_decisions = {}: must be >= 0", max_cached_decisions));
  }
  if (!std::isfinite(reach_tolerance) || reach_tolerance < 0.0) {
    return fail(fmt::format("reach_tolerance = {}: must be finite and >= 0", reach_tolerance));
  }
  return true;
}

OnlineSimulator::OnlineSimulator(const Scenario& scenario, const MissionPolicy& policy,
                                 const Options& options)
    : program_(std::make_shared<internal::OnlineProgram>()) {
  internal::ThrowIfInvalid(scenario);
  if (std::string why; !options.IsValid(&why)) {
    throw std::invalid_argument("OnlineSimulator::Options: " + why);
  }
  internal::OnlineProgram& p = *program_;
  p.scenario = scenario;
  p.policy = &policy;
  p.options = options;
  p.n = scenario.num_robots();
  p.k = scenario.num_checkpoints();
  for (int c = 0; c <= p.k; ++c) p.tau.push_back(scenario.CheckpointTime(c));
  for (const Robot& robot : scenario.robots) p.rates.push_back(robot.failure_rate);
  for (int i = 0; i < p.n; ++i) {
    for (int c = 0; c <= p.k; ++c) {
      p.thresholds.push_back(internal::SurvivalThreshold(p.rates[i], p.tau[c]));
    }
  }
}

double OnlineSimulator::Trial(std::uint64_t seed, std::int64_t trial) const {
  return program_->Sampled(seed, trial, nullptr);
}

TrialTrace OnlineSimulator::Trace(std::uint64_t seed, std::int64_t trial) const {
  return program_->SampledTrace(seed, trial, StopCondition{});
}

double OnlineSimulator::Reward(std::span<const double> failure_times) const {
  return program_->Given(failure_times, 0, nullptr);
}

TrialTrace OnlineSimulator::TraceOf(std::span<const double> failure_times,
                                    std::int64_t trial) const {
  return program_->GivenTrace(failure_times, trial, StopCondition{});
}

std::vector<double> OnlineSimulator::FailureTimes(std::uint64_t seed, std::int64_t trial) const {
  return internal::TrialFailureTimes(program_->rates, program_->tau.back(), seed, trial);
}

std::int64_t OnlineSimulator::policy_calls() const { return program_->calls.load(); }

std::vector<double> OnlineSimulator::Rewards(std::uint64_t seed, std::int64_t first,
                                             std::int64_t end, int threads,
                                             const StopCondition& stop) const {
  if (first < 0 || end <= first) {
    throw std::invalid_argument(fmt::format(
        "OnlineSimulator::Rewards: trials [{}, {}) are not a non-empty range", first, end));
  }
  return internal::LeadingTrials<double>(
      first, end, internal::ThreadCount(threads, end - first),
      [&](std::int64_t t, const StopCondition& cut) {
        return program_->Sampled(seed, t, nullptr, cut);
      },
      stop);
}

std::vector<double> OnlineSimulator::Rewards(std::span<const std::vector<double>> failure_times,
                                             int threads, const StopCondition& stop) const {
  if (failure_times.empty()) return {};
  const auto trials = static_cast<std::int64_t>(failure_times.size());
  return internal::LeadingTrials<double>(
      0, trials, internal::ThreadCount(threads, trials),
      [&](std::int64_t t, const StopCondition& cut) {
        return program_->Given(failure_times[t], t, nullptr, cut);
      },
      stop);
}

std::vector<TrialTrace> OnlineSimulator::Traces(std::uint64_t seed, std::int64_t first,
                                                std::int64_t end, int threads,
                                                const StopCondition& stop) const {
  if (first < 0 || end <= first) {
    throw std::invalid_argument(fmt::format(
        "OnlineSimulator::Traces: trials [{}, {}) are not a non-empty range", first, end));
  }
  return internal::LeadingTrials<TrialTrace>(
      first, end, internal::ThreadCount(threads, end - first),
      [&](std::int64_t t, const StopCondition& cut) {
        return program_->SampledTrace(seed, t, cut);
      },
      stop);
}

std::vector<TrialTrace> OnlineSimulator::Traces(std::span<const std::vector<double>> failure_times,
                                                int threads, const StopCondition& stop) const {
  if (failure_times.empty()) return {};
  const auto trials = static_cast<std::int64_t>(failure_times.size());
  return internal::LeadingTrials<TrialTrace>(
      0, trials, internal::ThreadCount(threads, trials),
      [&](std::int64_t t, const StopCondition& cut) {
        return program_->GivenTrace(failure_times[t], t, cut);
      },
      stop);
}

PairedDifference Paired(std::span<const double> a, std::span<const double> b) {
  if (a.size() != b.size() || a.empty()) {
    throw std::invalid_argument(fmt::format(
        "Paired: {} and {} rewards: need the same non-zero number of trials", a.size(), b.size()));
  }
  PairedDifference paired;
  paired.trials = static_cast<std::int64_t>(a.size());
  const double count = static_cast<double>(a.size());
  double sum = 0.0;
  for (std::size_t t = 0; t < a.size(); ++t) sum += a[t] - b[t];
  paired.mean = sum / count;
  if (a.size() < 2) {
    paired.standard_error = std::numeric_limits<double>::quiet_NaN();
    return paired;
  }
  double squares = 0.0;
  for (std::size_t t = 0; t < a.size(); ++t) {
    const double x = a[t] - b[t] - paired.mean;
    squares += x * x;
  }
  paired.standard_error = std::sqrt(squares / (count - 1.0) / count);
  return paired;
}

Simulator::Summary OnlineSimulator::Run(const Simulator::Options& options,
                                        const StopCondition& stop) const {
  const auto start = internal::Clock::now();
  if (std::string why; !options.IsValid(&why)) {
    throw std::invalid_argument("Simulator::Options: " + why);
  }
  const int threads = internal::ThreadCount(options.num_threads, options.trials);
  SimulationTermination termination = SimulationTermination::kCompleted;
  const std::vector<double> rewards = internal::RunRewards(
      options.trials, threads,
      [&](std::int64_t t, const StopCondition& cut) {
        return program_->Sampled(options.seed, t, nullptr, cut);
      },
      options, stop, &termination);
  Simulator::Summary summary;
  if (termination == SimulationTermination::kCompleted) {
    summary = Simulator::SummariseAsRun(options, rewards);
    summary.message = fmt::format("{} trials on {} threads, {} decisions", rewards.size(), threads,
                                  policy_calls());
  } else {
    summary = internal::RunSummary(rewards, options, options.trials, termination, threads);
  }
  summary.num_threads = threads;
  summary.seconds = internal::SecondsSince(start);
  summary.trials_per_second =
      summary.seconds > 0.0 ? static_cast<double>(summary.trials) / summary.seconds : 0.0;
  return summary;
}

Simulator::Summary OnlineSimulator::Replay(std::span<const std::vector<double>> failure_times,
                                           const Simulator::Options& options,
                                           const StopCondition& stop) const {
  const auto start = internal::Clock::now();
  if (failure_times.empty()) throw std::invalid_argument("OnlineSimulator::Replay: no trials");
  const auto trials = static_cast<std::int64_t>(failure_times.size());
  const int threads = internal::ThreadCount(options.num_threads, trials);
  SimulationTermination termination = SimulationTermination::kCompleted;
  const std::vector<double> rewards = internal::RunRewards(
      trials, threads,
      [&](std::int64_t t, const StopCondition& cut) {
        return program_->Given(failure_times[t], t, nullptr, cut);
      },
      options, stop, &termination);
  Simulator::Options summary_options = options;
  summary_options.seed = 0;
  Simulator::Summary summary =
      termination == SimulationTermination::kCompleted
          ? SummariseRewards(rewards, summary_options)
          : internal::RunSummary(rewards, summary_options, trials, termination, threads);
  summary.num_threads = threads;
  summary.seconds = internal::SecondsSince(start);
  summary.trials_per_second =
      summary.seconds > 0.0 ? static_cast<double>(summary.trials) / summary.seconds : 0.0;
  return summary;
}

namespace {

std::string JsonString(std::string_view text) {
  std::string out = "\"";
  for (char c : text) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      out += fmt::format("\\u{:04x}", static_cast<unsigned char>(c));
    } else {
      out += c;
    }
  }
  return out + "\"";
}

// JSON has no infinity or NaN: null.
std::string JsonNumber(double value) {
  return std::isfinite(value) ? fmt::format("{:.17g}", value) : std::string("null");
}

}  // namespace

std::string TraceJsonLine(const Scenario& scenario, const TrialTrace& trace) {
  std::string line = fmt::format("{{\"trial\": {}, \"reward\": {}, \"checkpoints\": [", trace.trial,
                                 JsonNumber(trace.reward));
  for (std::size_t c = 0; c < trace.checkpoints.size(); ++c) {
    const TrialTrace::Checkpoint& checkpoint = trace.checkpoints[c];
    line += fmt::format("{}{{\"time\": {}, \"positions\": {{", c ? ", " : "",
                        JsonNumber(checkpoint.time));
    for (std::size_t r = 0; r < checkpoint.positions.size(); ++r) {
      const auto& [robot, at] = checkpoint.positions[r];
      line +=
          fmt::format("{}{}: [{}, {}]", r ? ", " : "", JsonString(scenario.robots.at(robot).name),
                      JsonNumber(at.x()), JsonNumber(at.y()));
    }
    line += "}}";
  }
  line += "], \"completions\": [";
  for (std::size_t i = 0; i < trace.completions.size(); ++i) {
    const TrialTrace::Completion& done = trace.completions[i];
    line += fmt::format(
        "{}{{\"robot\": {}, \"destination\": {}, \"time\": {}, \"reported_at\": {}, "
        "\"counted\": {}, \"reward\": {}}}",
        i ? ", " : "", JsonString(scenario.robots.at(done.robot).name),
        JsonString(scenario.destinations.at(done.destination).name), JsonNumber(done.time),
        JsonNumber(done.reported_at), done.counted ? "true" : "false", JsonNumber(done.reward));
  }
  return line + "]}";
}

}  // namespace hedge

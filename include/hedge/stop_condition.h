// StopCondition: when a long computation (planner, schedule search, simulator) must stop early.
// One value passed down to every loop, checked inside it: a deadline, a cancellation token, or
// both (OMPL's PlannerTerminationCondition). Copies share the token, so a Cancel() from another
// thread (a Ctrl-C handler, a Python binding) reaches every copy.
#pragma once

#include <atomic>
#include <chrono>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

namespace hedge {

// A flag one thread sets and others poll. Copies share the flag.
class CancellationToken {
 public:
  CancellationToken() : flag_(std::make_shared<std::atomic<bool>>(false)) {}
  void Cancel() const { flag_->store(true, std::memory_order_relaxed); }
  bool IsCancelled() const { return flag_->load(std::memory_order_relaxed); }

 private:
  std::shared_ptr<std::atomic<bool>> flag_;
};

class StopCondition {
 public:
  using Clock = std::chrono::steady_clock;
  enum class Reason {
    kNone,       // keep going
    kDeadline,   // the deadline has passed
    kCancelled,  // the token was cancelled
  };

  // Never stops.
  StopCondition() = default;
  // Stops `seconds` from now; 0 (or infinity) means no deadline. Throws std::invalid_argument
  // for a negative or NaN budget.
  static StopCondition AfterSeconds(double seconds);

  // This condition, also stopping at `deadline` (the earlier deadline wins).
  StopCondition WithDeadline(Clock::time_point deadline) const;
  // This condition, also stopping `seconds` from now (0 or infinity: unchanged).
  StopCondition WithBudget(double seconds) const;
  // This condition, also stopping when `token` is cancelled (replaces an earlier token).
  StopCondition WithToken(CancellationToken token) const;

  // Why it should stop now; kNone to keep going. The token is checked before the clock.
  Reason Check() const;
  bool ShouldStop() const { return Check() != Reason::kNone; }

  const std::optional<Clock::time_point>& deadline() const { return deadline_; }
  // Seconds until the deadline (negative once past it); infinity without one.
  double SecondsLeft() const;

 private:
  std::optional<Clock::time_point> deadline_;
  std::optional<CancellationToken> token_;
};

std::string_view ToString(StopCondition::Reason reason);

// Thrown by a call that has no result short of its end when its StopCondition stops it: a
// rule-based baseline is its rule at every node, so a part of it is no baseline. (Searches
// return their best result so far instead.) what() names the call and the reason.
class StoppedError : public std::runtime_error {
 public:
  StoppedError(const std::string& what, StopCondition::Reason reason)
      : std::runtime_error(what), reason_(reason) {}
  StopCondition::Reason reason() const { return reason_; }

 private:
  StopCondition::Reason reason_;
};

}  // namespace hedge

#include "hedge/stop_condition.h"

#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

#include "enum_names.h"

namespace hedge {

StopCondition StopCondition::AfterSeconds(double seconds) {
  return StopCondition().WithBudget(seconds);
}

StopCondition StopCondition::WithDeadline(Clock::time_point deadline) const {
  StopCondition result = *this;
  if (!result.deadline_ || deadline < *result.deadline_) result.deadline_ = deadline;
  return result;
}

StopCondition StopCondition::WithBudget(double seconds) const {
  if (std::isnan(seconds) || seconds < 0) {
    throw std::invalid_argument(
        fmt::format("StopCondition: budget = {} s must be >= 0 (0 = no limit)", seconds));
  }
  // Beyond a century the clock arithmetic could overflow; it is no limit in practice.
  if (seconds == 0 || seconds > 3e9) return *this;
  return WithDeadline(Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                         std::chrono::duration<double>(seconds)));
}

StopCondition StopCondition::WithToken(CancellationToken token) const {
  StopCondition result = *this;
  result.token_ = std::move(token);
  return result;
}

StopCondition::Reason StopCondition::Check() const {
  if (token_ && token_->IsCancelled()) return Reason::kCancelled;
  if (deadline_ && Clock::now() >= *deadline_) return Reason::kDeadline;
  return Reason::kNone;
}

double StopCondition::SecondsLeft() const {
  if (!deadline_) return std::numeric_limits<double>::infinity();
  return std::chrono::duration<double>(*deadline_ - Clock::now()).count();
}

namespace {
constexpr internal::EnumNames<StopCondition::Reason, 3> kReasonNames = {{
    {StopCondition::Reason::kNone, "none"},
    {StopCondition::Reason::kDeadline, "deadline"},
    {StopCondition::Reason::kCancelled, "cancelled"},
}};
static_assert(internal::IsCompleteTable(kReasonNames));
}  // namespace

std::string_view ToString(StopCondition::Reason reason) {
  return internal::NameOf(kReasonNames, reason);
}

}  // namespace hedge

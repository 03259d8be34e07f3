// FailureRate: a robot's failure rate lambda(t), piecewise constant in absolute time
// (docs/model.md, "Failure rates over time"), and the one place that turns it into survival
// probabilities and failure times.
#pragma once

#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace hedge {

// One piece of a schedule: `rate` on (the previous piece's until, until]; the first piece
// starts at 0 and the last one runs for ever (until = +infinity).
struct RatePiece {
  double until = std::numeric_limits<double>::infinity();
  double rate = 0.0;
  friend bool operator==(const RatePiece&, const RatePiece&) = default;
};

// A plain value, checked by Scenario::IsValid (pieces non-empty, every until but the last
// finite, > 0 and increasing, the last one +infinity, every rate finite and >= 0); the
// functions below assume a valid schedule.
struct FailureRate {
  std::vector<RatePiece> pieces = {RatePiece{}};

  FailureRate() = default;
  // A constant rate: the one-piece schedule. Implicit, as in the files, where a number is one.
  // NOLINTNEXTLINE(google-explicit-constructor)
  FailureRate(double rate) : pieces{RatePiece{.rate = rate}} {}
  explicit FailureRate(std::vector<RatePiece> schedule) : pieces(std::move(schedule)) {}

  bool IsConstant() const { return pieces.size() == 1; }
  // The rate of a constant FailureRate; throws std::logic_error for a schedule of several
  // pieces (which has no single rate).
  double rate() const;
  // lambda(t) (the piece whose (start, until] holds t; the first piece's at 0).
  double At(double t) const;
  // The integral of lambda over (from, to], 0 <= from <= to. For a constant rate exactly
  // rate * (to - from), so that every number computed before schedules existed is unchanged.
  double Hazard(double from, double to) const;
  // exp(-Hazard(from, to)): the chance that a robot alive at `from` is alive at `to`.
  double Survival(double from, double to) const;
  // The inverse of the cumulative hazard: the time t with Hazard(0, t) = h (h >= 0), the
  // failure time of a draw with -ln(u) = h; +infinity when the hazard never reaches h.
  double TimeAtHazard(double h) const;
  // The rate from time `t` on, with `t` as the new time 0 (the remaining mission from a
  // checkpoint at t: docs/model.md, "The policy at execution time").
  FailureRate From(double t) const;

  friend bool operator==(const FailureRate&, const FailureRate&) = default;
};

// "0.1" for a constant rate, "0.01 until 20, then 0.05" for a schedule (figure captions,
// messages).
std::string ToString(const FailureRate& rate);

}  // namespace hedge

// Piecewise-constant failure rates (docs/model.md, "Failure rates over time"): the integral of
// the rate over an interval and its inverse, the only places where a rate becomes a
// probability or a failure time.
#include "hedge/failure_rate.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

namespace hedge {

double FailureRate::rate() const {
  if (!IsConstant()) {
    throw std::logic_error(
        fmt::format("FailureRate::rate(): a schedule of {} pieces ({}) has no single rate",
                    pieces.size(), ToString(*this)));
  }
  return pieces.front().rate;
}

double FailureRate::At(double t) const {
  for (const RatePiece& piece : pieces) {
    if (t <= piece.until) return piece.rate;
  }
  return pieces.back().rate;
}

double FailureRate::Hazard(double from, double to) const {
  // Piece by piece, each rate times its overlap with (from, to]. For one piece the sum is
  // 0 + rate * (to - from): bit for bit the constant rate's exponent.
  double hazard = 0.0;
  double start = 0.0;
  for (const RatePiece& piece : pieces) {
    const double low = std::max(from, start);
    const double high = std::min(to, piece.until);
    if (high > low) hazard += piece.rate * (high - low);
    start = piece.until;
    if (start >= to) break;
  }
  return hazard;
}

double FailureRate::Survival(double from, double to) const { return std::exp(-Hazard(from, to)); }

double FailureRate::TimeAtHazard(double h) const {
  double start = 0.0;
  for (const RatePiece& piece : pieces) {
    if (piece.rate > 0.0) {
      // For the last (or only) piece the length is infinite and the answer start + h / rate:
      // for a constant rate -ln(u) / rate as before.
      const double in_piece = piece.rate * (piece.until - start);
      if (h <= in_piece) return start + h / piece.rate;
      h -= in_piece;
    }
    start = piece.until;
  }
  return std::numeric_limits<double>::infinity();
}

FailureRate FailureRate::From(double t) const {
  if (t == 0.0) return *this;
  std::vector<RatePiece> rest;
  for (const RatePiece& piece : pieces) {
    if (piece.until > t) rest.push_back({.until = piece.until - t, .rate = piece.rate});
  }
  if (rest.empty()) rest.push_back({.rate = pieces.back().rate});
  return FailureRate(std::move(rest));
}

std::string ToString(const FailureRate& rate) {
  std::string text;
  for (std::size_t p = 0; p < rate.pieces.size(); ++p) {
    const RatePiece& piece = rate.pieces[p];
    if (p > 0) text += ", then ";
    text += fmt::format("{}", piece.rate);
    if (p + 1 < rate.pieces.size()) text += fmt::format(" until {}", piece.until);
  }
  return text;
}

}  // namespace hedge

// An independent second copy of the model's leaf rules, written from docs/model.md ("How the
// robots move and decide", "Reward") without calling the library's rules, so that tests can
// check src/model/leaf_rules.* against it. Deliberately plain: loops over the checkpoints
// instead of a binary search, and exhaustive search instead of an assignment algorithm.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <vector>

#include <Eigen/Core>

#include "hedge/scenario.h"

namespace hedge::oracle {

// tau_j with tau_0 = 0.
inline double Tau(const Scenario& s, int j) { return j == 0 ? 0.0 : s.checkpoints[j - 1]; }

// psi = M_d - c * t_a for driving straight from `from` at tau_j.
inline double Arrival(const Scenario& s, int robot, int j, const Eigen::Vector2d& from, int d) {
  const Eigen::Vector2d gap = s.destinations[d].position - from;
  return Tau(s, j) + std::hypot(gap.x(), gap.y()) / s.robots[robot].speed;
}
inline double Psi(const Scenario& s, int robot, int j, const Eigen::Vector2d& from, int d) {
  return s.destinations[d].reward - s.time_cost * Arrival(s, robot, j, from, d);
}

// "The first checkpoint after the decision that ordered it at or after t_a", or tau_k when
// t_a > tau_k; with no checkpoints at all nobody fails, and 0 stands for "no report needed".
inline int ReportAt(const Scenario& s, int ordered_at, double arrival) {
  const int k = s.num_checkpoints();
  for (int r = ordered_at + 1; r <= k; ++r) {
    if (Tau(s, r) >= arrival) return r;
  }
  return k;
}

// The cumulative hazard Lambda(t) of a rate schedule (docs/model.md, "Failure rates over
// time"), summed piece by piece as rate * (time spent in the piece by t).
inline double CumulativeHazard(const FailureRate& rate, double t) {
  double total = 0.0, start = 0.0;
  for (const RatePiece& piece : rate.pieces) {
    if (t > start) total += piece.rate * (std::min(t, piece.until) - start);
    start = piece.until;
  }
  return total;
}

// Chance of being alive at tau_to given alive at tau_from: a product of per-interval
// survivals p_ij = exp(-lambda_i (tau_j - tau_{j-1})), for a schedule
// exp(-(Lambda(tau_j) - Lambda(tau_{j-1}))).
inline double Survive(const Scenario& s, int robot, int from, int to) {
  const FailureRate& rate = s.robots[robot].failure_rate;
  double p = 1.0;
  for (int j = from + 1; j <= to; ++j) {
    p *= rate.IsConstant() ? std::exp(-rate.pieces[0].rate * (Tau(s, j) - Tau(s, j - 1)))
                           : std::exp(-(CumulativeHazard(rate, Tau(s, j)) -
                                        CumulativeHazard(rate, Tau(s, j - 1))));
  }
  return p;
}

// Expected counted reward of a drive ordered at tau_j.
inline double Counted(const Scenario& s, int robot, int j, const Eigen::Vector2d& from, int d) {
  const double arrival = Arrival(s, robot, j, from, d);
  return Survive(s, robot, j, ReportAt(s, j, arrival)) * Psi(s, robot, j, from, d);
}

// The lone survivor's value: the best expected counted reward over the open destinations
// (open[d]), or 0 when none is open or, with idling allowed, when idling (0) is better.
inline double LoneValue(const Scenario& s, int robot, int j, const Eigen::Vector2d& from,
                        const std::vector<bool>& open) {
  bool any = false;
  double best = 0.0;
  for (int d = 0; d < s.num_destinations(); ++d) {
    if (!open[d]) continue;
    const double value = Counted(s, robot, j, from, d);
    if (!any || value > best) best = value;
    any = true;
  }
  if (!any) return 0.0;
  return s.robots_may_idle ? std::max(best, 0.0) : best;
}

// The final assignment's total psi over every assignment of robots[r] (at positions[r]) to
// distinct open destinations: exactly min(#robots, #open) pairs, or any number with idling.
inline double AssignmentValue(const Scenario& s, int j, const std::vector<int>& robots,
                              const std::vector<Eigen::Vector2d>& positions,
                              const std::vector<bool>& open) {
  int num_open = 0;
  for (bool o : open) num_open += o ? 1 : 0;
  const int pairs = std::min(static_cast<int>(robots.size()), num_open);
  double best = -INFINITY;
  std::function<void(std::size_t, int, std::uint64_t, double)> search =
      [&](std::size_t r, int used, std::uint64_t taken, double total) {
        if (r == robots.size()) {
          if (s.robots_may_idle || used == pairs) best = std::max(best, total);
          return;
        }
        search(r + 1, used, taken, total);  // robots[r] gets nothing
        for (int d = 0; d < s.num_destinations(); ++d) {
          if (!open[d] || ((taken >> d) & 1u)) continue;
          search(r + 1, used + 1, taken | (std::uint64_t{1} << d),
                 total + Psi(s, robots[r], j, positions[r], d));
        }
      };
  search(0, 0, 0, 0.0);
  return best;
}

}  // namespace hedge::oracle

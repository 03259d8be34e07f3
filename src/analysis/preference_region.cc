#include "analysis/preference_region.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace hedge::internal {

double LoneReward(const Scenario& scenario, int destination, double speed,
                  const Eigen::Vector2d& q) {
  const Destination& d = scenario.destinations[destination];
  return d.reward - scenario.time_cost * (d.position - q).norm() / speed;
}

int PreferredDestination(const Scenario& scenario, double speed, const Eigen::Vector2d& q) {
  if (scenario.num_destinations() == 0 || !(speed > 0)) {
    throw std::invalid_argument(
        fmt::format("PreferredDestination: need a destination and speed > 0 (got {} and {})",
                    scenario.num_destinations(), speed));
  }
  int best = 0;
  double best_reward = LoneReward(scenario, 0, speed, q);
  for (int j = 1; j < scenario.num_destinations(); ++j) {
    const double reward = LoneReward(scenario, j, speed, q);
    if (reward > best_reward) {
      best = j;
      best_reward = reward;
    }
  }
  return best;
}

std::vector<int> PreferenceGrid(const Scenario& scenario, double speed, const Eigen::Vector2d& lo,
                                const Eigen::Vector2d& hi, int columns, int rows) {
  std::vector<int> grid;
  grid.reserve(static_cast<std::size_t>(std::max(columns, 0)) * std::max(rows, 0));
  const Eigen::Vector2d cell = (hi - lo).cwiseQuotient(Eigen::Vector2d(columns, rows));
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < columns; ++c) {
      const Eigen::Vector2d q = lo + Eigen::Vector2d((c + 0.5) * cell.x(), (r + 0.5) * cell.y());
      grid.push_back(PreferredDestination(scenario, speed, q));
    }
  }
  return grid;
}

PreferenceRegion SecondDestinationRegion(const Scenario& scenario, double speed,
                                         const Eigen::Vector2d& centre, double radius) {
  if (scenario.num_destinations() != 2 || !(speed > 0)) {
    throw std::invalid_argument(
        fmt::format("SecondDestinationRegion: need 2 destinations and speed > 0 (got {} and {})",
                    scenario.num_destinations(), speed));
  }
  const Eigen::Vector2d d1 = scenario.destinations[0].position;
  const Eigen::Vector2d d2 = scenario.destinations[1].position;
  PreferenceRegion region;
  region.offset = speed * (scenario.destinations[1].reward - scenario.destinations[0].reward) /
                  scenario.time_cost;
  const double a = region.offset;
  const double distance = (d2 - d1).norm();
  // |d2 - q| - |d1 - q| always lies in [-distance, distance].
  if (distance == 0.0 ? a > 0 : a >= distance) {
    region.kind = PreferenceRegion::Kind::kSecondEverywhere;
    return region;
  }
  if (distance == 0.0 ? a <= 0 : a <= -distance) {
    region.kind = PreferenceRegion::Kind::kFirstEverywhere;
    return region;
  }
  // Local frame: origin at the midpoint, x along d1 -> d2 (foci at -+distance/2). The level set
  // |d2 - q| - |d1 - q| = a is the branch x = -(a/2) cosh(s), y = B sinh(s) with
  // B^2 = (distance/2)^2 - (a/2)^2: on d1's side for a > 0, d2's for a < 0. d2 wins to its right.
  const Eigen::Vector2d mid = (d1 + d2) / 2;
  const Eigen::Vector2d u = (d2 - d1) / distance;
  const Eigen::Vector2d w(-u.y(), u.x());
  const double half_width = (centre - mid).norm() + radius + distance;
  const double b = std::sqrt(distance * distance / 4 - a * a / 4);
  const double s_max = std::asinh(half_width / b);
  constexpr int kSamples = 720;
  double far_x = half_width;
  for (int i = 0; i <= kSamples; ++i) {
    const double s = -s_max + 2 * s_max * i / kSamples;
    const double x = -(a / 2) * std::cosh(s);
    far_x = std::max(far_x, std::abs(x) + half_width);
    region.boundary.push_back(mid + x * u + b * std::sinh(s) * w);
  }
  region.far_side = {mid + far_x * u + half_width * w, mid + far_x * u - half_width * w};
  return region;
}

}  // namespace hedge::internal

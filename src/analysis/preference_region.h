// Where a lone robot prefers each destination (thesis eq. (17), generalised to m destinations):
// the geometry behind the plan and sweep figures' shading. Domain logic, no pixels.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "hedge/scenario.h"

namespace hedge::internal {

// What a lone robot of `speed` at q earns by driving straight to destination d, apart from the
// time already spent (the same for every d): M_d - c |d - q| / v (docs/model.md, lone survivor).
double LoneReward(const Scenario& scenario, int destination, double speed,
                  const Eigen::Vector2d& q);

// The destination a lone robot at q prefers: argmax_d LoneReward (the lowest index on a tie).
// With two destinations this is the side of the eq. (17) hyperbola q lies on. Requires at
// least one destination and speed > 0.
int PreferredDestination(const Scenario& scenario, double speed, const Eigen::Vector2d& q);

// The preferred destination at the centre of every cell of a `columns` x `rows` grid over the
// box [lo, hi] (row 0 at lo.y()), row-major: the raster the figures shade with more than two
// destinations.
std::vector<int> PreferenceGrid(const Scenario& scenario, double speed, const Eigen::Vector2d& lo,
                                const Eigen::Vector2d& hi, int columns, int rows);

// Where a lone robot prefers the scenario's second destination over its first (thesis eq. (17)).
// From q it earns M_d - c (t + |d - q| / v) at d, so it prefers d2 iff
//   |d2 - q| - |d1 - q| < offset,  offset = v (M2 - M1) / c,
// the inside of one branch of a hyperbola with foci d1 and d2.
struct PreferenceRegion {
  enum class Kind {
    kSplit,             // the branch below divides the plane
    kFirstEverywhere,   // offset <= -|d2 - d1|: d1 wins everywhere
    kSecondEverywhere,  // offset >= |d2 - d1| (thesis Figure 12): d2 wins everywhere
  };
  Kind kind = Kind::kSplit;
  double offset = 0.0;
  // kSplit: the branch, sampled from one end to the other (plane coordinates), far enough to
  // leave a disc of the requested radius; the d2 region is this polyline closed round the far
  // side by `far_side` (two more vertices).
  std::vector<Eigen::Vector2d> boundary;
  std::vector<Eigen::Vector2d> far_side;
};

// Requires two destinations and speed > 0. The boundary extends beyond the disc of `radius`
// around `centre`.
PreferenceRegion SecondDestinationRegion(const Scenario& scenario, double speed,
                                         const Eigen::Vector2d& centre, double radius);

}  // namespace hedge::internal

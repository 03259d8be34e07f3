// hedge::internal pieces of src/render.cc that tests check directly.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "hedge/scenario.h"

namespace hedge::internal {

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

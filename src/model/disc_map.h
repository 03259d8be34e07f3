// The map that keeps a waypoint inside its reach disc while L-BFGS runs unconstrained. A model
// fact (where a robot can be at the next checkpoint), used by the planner and by toward:R=D.
//
// Waypoints are parameterised as w = p + R * sin(|u|) * u / |u|, p the robot's position at the
// node and R its reach: a smooth map of the whole plane onto the closed disc, so L-BFGS runs
// unconstrained and a waypoint on the circle (where the thesis' optima lie) is an interior
// critical point in u rather than a point at infinity.
#pragma once

#include <Eigen/Core>

namespace hedge::internal {

// The unit-disc point sin(|u|) u / |u| of the parameter u.
Eigen::Vector2d DiscPoint(const Eigen::Vector2d& u);

// DiscPoint(u) with its Jacobian J = sinc I + radial u u^T, from one sine and cosine: an
// objective's gradient needs both at every waypoint, and computing them apart took 15% of a
// two-robot plan at k = 1,024.
struct DiscMapAt {
  Eigen::Vector2d point;
  double sinc;
  double radial;
};
DiscMapAt DiscMapOf(const Eigen::Vector2d& u);

// J^T g for the map at u (the Jacobian is symmetric).
Eigen::Vector2d DiscJacobianTimes(const DiscMapAt& at, const Eigen::Vector2d& u,
                                  const Eigen::Vector2d& g);

// Transposed Jacobian of DiscPoint times g.
Eigen::Vector2d DiscPointJacobianTimes(const Eigen::Vector2d& u, const Eigen::Vector2d& g);

// The inverse on the disc: the u with the smallest norm that maps to offset (|offset| <= 1).
Eigen::Vector2d DiscParameter(const Eigen::Vector2d& offset);

}  // namespace hedge::internal

#include "model/disc_map.h"

#include <algorithm>
#include <cmath>

namespace hedge::internal {

Eigen::Vector2d DiscPoint(const Eigen::Vector2d& u) {
  const double r = u.norm();
  const double sinc = r < 1e-4 ? 1.0 - r * r / 6.0 : std::sin(r) / r;
  return sinc * u;
}

DiscMapAt DiscMapOf(const Eigen::Vector2d& u) {
  const double r = u.norm();
  DiscMapAt at;
  if (r < 1e-4) {
    at.sinc = 1.0 - r * r / 6.0;
    at.radial = -1.0 / 3.0 + r * r / 30.0;
  } else {
    at.sinc = std::sin(r) / r;  // the compiler makes one sincos call of the two
    at.radial = (std::cos(r) - at.sinc) / (r * r);
  }
  at.point = at.sinc * u;
  return at;
}

Eigen::Vector2d DiscJacobianTimes(const DiscMapAt& at, const Eigen::Vector2d& u,
                                  const Eigen::Vector2d& g) {
  return at.sinc * g + at.radial * u * u.dot(g);
}

Eigen::Vector2d DiscPointJacobianTimes(const Eigen::Vector2d& u, const Eigen::Vector2d& g) {
  return DiscJacobianTimes(DiscMapOf(u), u, g);
}

Eigen::Vector2d DiscParameter(const Eigen::Vector2d& offset) {
  const double s = std::min(offset.norm(), 1.0);
  if (s < 1e-12) return offset;
  return offset * (std::asin(s) / s);
}

}  // namespace hedge::internal

#include "model/disc_map.h"

#include <algorithm>
#include <cmath>

namespace hedge::internal {

Eigen::Vector2d DiscPoint(const Eigen::Vector2d& u) {
  const double r = u.norm();
  const double sinc = r < 1e-4 ? 1.0 - r * r / 6.0 : std::sin(r) / r;
  return sinc * u;
}

Eigen::Vector2d DiscPointJacobianTimes(const Eigen::Vector2d& u, const Eigen::Vector2d& g) {
  const double r = u.norm();
  double sinc, radial;  // J = sinc * I + radial * u u^T
  if (r < 1e-4) {
    sinc = 1.0 - r * r / 6.0;
    radial = -1.0 / 3.0 + r * r / 30.0;
  } else {
    sinc = std::sin(r) / r;
    radial = (std::cos(r) - sinc) / (r * r);
  }
  return sinc * g + radial * u * u.dot(g);
}

Eigen::Vector2d DiscParameter(const Eigen::Vector2d& offset) {
  const double s = std::min(offset.norm(), 1.0);
  if (s < 1e-12) return offset;
  return offset * (std::asin(s) / s);
}

}  // namespace hedge::internal

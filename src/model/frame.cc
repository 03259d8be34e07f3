// Frames (hedge/frame.h): the geodetic one through GeographicLib's LocalCartesian, the
// east-north-up plane tangent to the WGS84 ellipsoid at the origin.
#include "hedge/frame.h"

#include <cmath>
#include <string>
#include <utility>

#include <GeographicLib/LocalCartesian.hpp>
#include <fmt/format.h>

#include "enum_names.h"

namespace hedge {
namespace {

constexpr internal::EnumNames<FrameType, 2> kFrameTypeNames = {{
    {FrameType::kPlane, "plane"},
    {FrameType::kGeodetic, "geodetic"},
}};
static_assert(internal::IsCompleteTable(kFrameTypeNames));

// Lifting a plane point back onto the ellipsoid converges by a factor of about distance / Earth
// radius per round; three rounds are exact to rounding within hundreds of kilometres.
constexpr int kLiftRounds = 4;

bool CheckLatLon(const Eigen::Vector2d& p, std::string* why) {
  auto fail = [why](std::string message) {
    if (why != nullptr) *why = std::move(message);
    return false;
  };
  if (!(std::isfinite(p.x()) && p.x() >= -90 && p.x() <= 90)) {
    return fail(
        fmt::format("latitude {} out of range: must be in [-90, 90] degrees "
                    "(positions are [latitude, longitude])",
                    p.x()));
  }
  if (!(std::isfinite(p.y()) && p.y() >= -180 && p.y() <= 180)) {
    return fail(
        fmt::format("longitude {} out of range: must be in [-180, 180] degrees "
                    "(positions are [latitude, longitude])",
                    p.y()));
  }
  return true;
}

}  // namespace

std::string_view ToString(FrameType type) { return internal::NameOf(kFrameTypeNames, type); }

FrameType ParseFrameType(std::string_view text) {
  return internal::ParseName(kFrameTypeNames, "frame type", text);
}

Eigen::Vector2d Frame::ToPlane(const Eigen::Vector2d& written) const {
  if (!is_geodetic()) return written;
  const GeographicLib::LocalCartesian local(origin.x(), origin.y(), 0.0);
  double x = 0, y = 0, z = 0;
  local.Forward(written.x(), written.y(), 0.0, x, y, z);
  return {x, y};
}

Eigen::Vector2d Frame::FromPlane(const Eigen::Vector2d& planned) const {
  if (!is_geodetic()) return planned;
  const GeographicLib::LocalCartesian local(origin.x(), origin.y(), 0.0);
  // The plane point is the ellipsoid point whose east and north are (x, y): find its height
  // below the tangent plane (z < 0), so that ToPlane(FromPlane(p)) == p.
  double z = 0, lat = 0, lon = 0, h = 0;
  for (int round = 0; round < kLiftRounds; ++round) {
    local.Reverse(planned.x(), planned.y(), z, lat, lon, h);
    double x = 0, y = 0;
    local.Forward(lat, lon, 0.0, x, y, z);
  }
  local.Reverse(planned.x(), planned.y(), z, lat, lon, h);
  return {lat, lon};
}

bool Frame::IsValid(std::string* why) const {
  if (!is_geodetic()) return true;
  std::string problem;
  if (!CheckLatLon(origin, &problem)) {
    if (why != nullptr)
      *why = fmt::format("frame.origin = [{}, {}]: {}", origin.x(), origin.y(), problem);
    return false;
  }
  return true;
}

bool IsValidPosition(const Frame& frame, const Eigen::Vector2d& written, std::string* why) {
  if (!frame.is_geodetic()) return true;
  return CheckLatLon(written, why);
}

}  // namespace hedge

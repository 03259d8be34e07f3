// Frames: how a scenario's positions are written (docs/field-trials.md). Inside hedge every
// position is a point of the plane, in the scenario's length unit; a geodetic frame maps
// [latitude, longitude] in degrees onto that plane in metres (east, north) about an origin,
// with GeographicLib's LocalCartesian, and every output maps them back.
#pragma once

#include <string>
#include <string_view>

#include <Eigen/Core>

namespace hedge {

enum class FrameType {
  kPlane,     // positions are [x, y] in the scenario's unit (the default)
  kGeodetic,  // positions are [latitude, longitude] in degrees (WGS84); lengths in metres
};
std::string_view ToString(FrameType type);
// Inverse of ToString; throws std::invalid_argument naming the text.
FrameType ParseFrameType(std::string_view text);

struct Frame {
  FrameType type = FrameType::kPlane;
  // Geodetic frames: the point that becomes (0, 0), [latitude, longitude] in degrees.
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();

  bool is_geodetic() const { return type == FrameType::kGeodetic; }
  // A position as the scenario file writes it (plane: itself; geodetic: [lat, lon]) onto the
  // plane hedge plans in (geodetic: metres east and north of the origin, on the ellipsoid).
  Eigen::Vector2d ToPlane(const Eigen::Vector2d& written) const;
  // The inverse: a planned position as the scenario file would write it.
  Eigen::Vector2d FromPlane(const Eigen::Vector2d& planned) const;
  // True if the frame can be used: a geodetic origin with latitude in [-90, 90] and longitude
  // in [-180, 180]; else *why (unless null) names the field and value.
  bool IsValid(std::string* why) const;
};

// True if `written` is a valid position in `frame` (finite; geodetic: latitude in [-90, 90],
// longitude in [-180, 180]); else *why (unless null) says which coordinate is out of range.
bool IsValidPosition(const Frame& frame, const Eigen::Vector2d& written, std::string* why);

}  // namespace hedge

// hedge::internal layout of the figures: the named style (fonts, colours, margins, marker
// sizes) instead of pixel literals, the title, where the legend goes, and candidate places
// for labels.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "hedge/scenario.h"
#include "render/canvas.h"

namespace hedge::internal {

// Space kept free around a plot area for ticks, axis labels and the title (pixels).
struct Margins {
  double left = 0.0;
  double top = 0.0;
  double right = 0.0;
  double bottom = 0.0;
};

// Every size and colour the figures share, in pixels (points for PDF).
struct Style {
  Color ink{0.12, 0.12, 0.12};
  Color muted{0.35, 0.35, 0.35};
  // Jumps in sweeps.
  Color alert = HexColor("#d62728");
  double tick_font = kTickFont;
  double label_font = kLabelFont;
  double title_font = kTitleFont;
  // Tops of the title and the subtitle.
  double title_top = 12.0;
  double subtitle_top = 36.0;
  // Around the plan map, the convergence plot and the sweep's map.
  Margins plan{70, 70, 20, 52};
  Margins convergence{80, 70, 30, 62};
  Margins sweep{68, 70, 16, 0};  // (the sweep's bottom is its legend's: DrawSweepFigure)
  // Half the side of a destination's square, a robot start's radius, an arrow head's length.
  double destination_half = 7.0;
  double start_radius = 7.5;
  double arrow_head = 11.0;
  // Legend sample boxes (DrawLegend's).
  double sample_width = 28.0;
  double sample_height = 14.0;
};

// The style for `options`: the default, with the room for the title given to the data when
// the title is switched off (an empty title). Font scaling is the canvas' (Canvas::Scale).
Style FigureStyle(const RenderOptions& options);
// The title to draw: the option's when set (empty: none), else `fallback`.
std::string TitleText(const RenderOptions& options, const std::string& fallback);

// "25.0%", "22.61%": two decimals, the second dropped when it is zero (the thesis' style).
std::string Percent(double probability);
// Four significant digits, no trailing zeros.
std::string Trimmed(double value);

// Title (bold) and subtitle centred at the top; an empty title draws neither. Returns the
// bottom of what was drawn (0 when nothing).
double DrawTitle(const Canvas& canvas, const Style& style, const std::string& title,
                 const std::string& subtitle);

// A destination: a dark square with a white outline.
void DrawDestinationMarker(const Canvas& canvas, const Style& style, const Eigen::Vector2d& c,
                           double half);

// A robot's start marker (pixels): a disc, or its slice of one disc shared by the robots
// drawn at the same start (so that none hides another), slightly larger so the slices read as
// one marker. Angles in radians, clockwise on the page from straight up.
struct StartMarker {
  int robot = -1;
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  double radius = 0.0;
  bool whole = true;
  double from_angle = 0.0;
  double to_angle = 0.0;
};
// The markers of `robots` (indices into s.robots), each the size of a disc of `radius`.
std::vector<StartMarker> StartMarkers(const Scenario& s, const std::vector<int>& robots,
                                      const Axes& axes, double radius);
void DrawStartMarker(const Canvas& canvas, const Style& style, const StartMarker& marker);

// Where the map and its legend go: beside the map or under it, whichever leaves the map the
// larger scale for data of `data` extent.
struct MapLayout {
  Rect map;
  Rect legend;  // the legend's top-left and width; its height is LegendHeight's
  int legend_columns = 1;
};
// force_columns > 0: the legend under the map in that many columns, whatever the map's scale.
MapLayout LayOutMapAndLegend(const Canvas& canvas, const Style& style,
                             const std::vector<LegendEntry>& legend, const Eigen::Vector2d& data,
                             int force_columns = 0);

// An arrow head (pixels): a triangle with its tip at `tip`, pointing along the unit vector
// `direction`, `length` long (DrawArrowHead draws it).
struct ArrowHeadGeometry {
  Eigen::Vector2d tip = Eigen::Vector2d::Zero();
  Eigen::Vector2d direction = Eigen::Vector2d::UnitY();
  double length = 0.0;
};
// The head of the arrow along a robot's way into the destination marker at `path.back()`
// (pixels; `path.front()` is the robot's start marker). It points along the path's last
// segment of nonzero length (down the page when the whole path is one point), its tip just
// outside the destination marker; the head keeps clear of the start marker: shortened to fit
// between the two markers, or, when they nearly touch, behind the start, pointing across it.
ArrowHeadGeometry ArrowIntoDestination(const std::vector<Eigen::Vector2d>& path,
                                       const Style& style);
// The radius that a robot's start marker covers, shared starts' larger slices included.
double StartMarkerRadius(const Style& style);

// Candidate label boxes w x h for the segment a -> b (pixels), nearest the start first.
std::vector<Rect> AlongSegment(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double w,
                               double h);
// Candidate boxes w x h around a point (pixels), `gap` away: the four diagonals first.
std::vector<Rect> AroundPoint(const Eigen::Vector2d& p, double w, double h, double gap);
double DistanceToSegment(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                         const Eigen::Vector2d& b);

}  // namespace hedge::internal

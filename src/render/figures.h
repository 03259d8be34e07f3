// hedge::internal: the figures render.cc dispatches to, one source file each.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "hedge/render/render.h"
#include "hedge/render/schedule_figure.h"
#include "render/canvas.h"
#include "render/layout.h"

namespace hedge::internal {

struct PlanLabels;
// `drawn` (unless null) receives the labels, marks and legend exactly as drawn (tests).
void DrawPlanFigure(const Canvas& canvas, const Plan& plan, const RenderOptions& options,
                    PlanLabels* drawn = nullptr);

// A label of the plan figure where it is drawn: `box` is the room the placer reserved (pixels
// of the canvas), the text centred in it; route labels sit on a white box framed in `frame`.
struct PlacedLabel {
  std::string text;
  Rect box;
  Color color;
  std::optional<Color> frame;
  // The robot the label belongs to (-1: a destination's name).
  int robot = -1;
  // What it names: a waypoint label's dot, a route label's arrow (from, to).
  std::optional<Eigen::Vector2d> dot;
  std::optional<std::pair<Eigen::Vector2d, Eigen::Vector2d>> arrow;
  // A name's marker: its robot's start or its destination.
  std::optional<Eigen::Vector2d> mark;
};
// One map of the plan figure as drawn: the whole plan, or one robot's (RenderOptions::layout
// kPerRobot), with the labels clipped to it and the marks they may name.
// A waypoint segment as stroked: decision node, robot, line width and opacity.
struct DrawnSegment {
  int node = -1;
  int robot = -1;
  double width = 0.0;
  double alpha = 0.0;
};
struct PlanPanel {
  int robot = -1;  // -1: every robot
  Rect map;
  std::vector<PlacedLabel> labels;
  // Every waypoint dot drawn, and every route's arrow (from, to), in pixels.
  std::vector<Eigen::Vector2d> dots;
  std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> arrows;
  std::vector<DrawnSegment> segments;
  // Every start and destination marker on the map (what a name could be taken for).
  std::vector<Eigen::Vector2d> markers;
  std::vector<int> arrow_robots;  // whose each of `arrows` is
};
// The labels DrawPlanFigure draws on `canvas`, as it places them, and the map they are clipped
// to (tests check that none overlaps another or is cut off, and that each names its own mark).
// `map`, `labels`, `dots` and `arrows` are every panel's together (`map`: the area of all);
// a label names a mark of its own panel.
struct PlanLabels {
  Rect map;
  std::vector<PlacedLabel> labels;
  std::vector<Eigen::Vector2d> dots;
  std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> arrows;
  std::vector<PlanPanel> panels;
  // Route arrows drawn one per robot and destination (RenderOptions::route_arrows).
  bool routes_aggregated = false;
  // The legend's box and how many entries it has (of how many it would need).
  Rect legend;
  int legend_entries = 0;
  int legend_wanted = 0;
  std::vector<std::string> legend_labels;  // the entries' texts, as drawn
};
PlanLabels PlacePlanLabels(const Canvas& canvas, const Plan& plan, const RenderOptions& options);
// An arrow of the plan figure into a destination: a route at an outcome (dashed) or a finish
// order (solid). `way` is the robot's way from its start through its positions at the
// checkpoints to the destination (pixels), `head` the arrow head drawn on it.
struct PlanArrow {
  int robot = -1;
  int destination = -1;
  bool finish = false;
  std::vector<Eigen::Vector2d> way;
  ArrowHeadGeometry head;
};
// The arrows DrawPlanFigure draws on `canvas`.
std::vector<PlanArrow> PlacePlanArrows(const Canvas& canvas, const Plan& plan,
                                       const RenderOptions& options);
// A figure's legend as drawn: its box (the canvas' units) and its entries' texts (tests).
struct DrawnLegend {
  Rect box;
  std::vector<std::string> labels;
};
// The sweep map's names as drawn (the box reserved, the marker it names) and the waypoint dots.
struct SweepLabels {
  struct Name {
    std::string text;
    Rect box;
    Eigen::Vector2d mark;
  };
  Rect map;
  std::vector<Name> names;
  std::vector<Eigen::Vector2d> dots;
  double dot_radius = 0.0;
  DrawnLegend legend;
};
void DrawSweepFigure(const Canvas& canvas, const SweepResult& sweep, const RenderOptions& options,
                     SweepLabels* drawn = nullptr);
// The starts the sweep's map draws on `map`: the watched robot's and, in a survival or rate
// sweep, the swept robot's, sliced as in the plan figure when they share a point.
std::vector<StartMarker> SweepStartMarkers(const SweepResult& sweep, const Axes& map);
// Throws std::invalid_argument for no series, or an empty or disordered one.
void CheckSeries(const std::vector<ConvergenceSeries>& series);
// The schedule figure, checked against what its figure needs by RenderScheduleToString.
// `legend` (unless null) receives the legend as drawn.
void DrawScheduleFigure(const Canvas& canvas, const ScheduleOptimizer::Result& result,
                        ScheduleFigure figure, const RenderOptions& options,
                        DrawnLegend* legend = nullptr);
// `legend` (unless null) receives the legend as drawn.
void DrawConvergenceFigure(const Canvas& canvas, const std::vector<ConvergenceSeries>& series,
                           const RenderOptions& options, DrawnLegend* legend = nullptr);

}  // namespace hedge::internal

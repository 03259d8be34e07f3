// The sweep figure (thesis Figure 13): on the left the watched robot's first waypoint for every
// swept value over its reach circle and the preference shading; on the right the expected
// reward and the waypoint's angle against the swept value, jumps marked.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "render/figures.h"
#include "render/layout.h"
#include "render/preference_shading.h"

namespace hedge::internal {
namespace {

constexpr double kSweepDot = 4.2;          // radius of a swept value's waypoint dot
constexpr double kSweepLegendSide = 10.0;  // between the legend and the canvas' sides
constexpr double kSweepAxisRoom = 44.0;    // under a panel, for its ticks and axis label

std::string SweepAxisLabel(const SweepResult& sweep) {
  const Scenario& s = sweep.scenario;
  switch (sweep.spec.parameter) {
    case SweepParameter::kSurvival:
      return fmt::format("{}'s probability of being alive at τ = {}", s.robots[sweep.target].name,
                         Trimmed(s.checkpoints.back()));
    case SweepParameter::kFailureRate:
      return fmt::format("{}'s failure rate", s.robots[sweep.target].name);
    case SweepParameter::kReward:
      return fmt::format("reward of {}", s.destinations[sweep.target].name);
    case SweepParameter::kCheckpoint:
      return fmt::format("checkpoint time τ{}", sweep.spec.checkpoint);
  }
  return "parameter";
}

bool HasFirstWaypoint(const SweepResult& sweep) {
  return std::any_of(sweep.points.begin(), sweep.points.end(),
                     [](const SweepPoint& p) { return p.first_waypoint.allFinite(); });
}

// The swept quantity in the thesis' notation: p, lambda or M(d).
std::string SweepSymbol(const SweepResult& sweep) {
  switch (sweep.spec.parameter) {
    case SweepParameter::kSurvival:
      return "p";
    case SweepParameter::kFailureRate:
      return "λ";
    case SweepParameter::kReward:
      return fmt::format("M({})", sweep.scenario.destinations[sweep.target].name);
    case SweepParameter::kCheckpoint:
      return fmt::format("τ{}", sweep.spec.checkpoint);
  }
  return "value";
}

// Angle of each waypoint around the watched robot's start, in degrees, unwrapped so that a
// smooth move stays smooth across +-180.
std::vector<double> WaypointAngles(const SweepResult& sweep) {
  const Eigen::Vector2d start = sweep.scenario.robots[sweep.watched].start;
  std::vector<double> angles;
  double previous = std::numeric_limits<double>::quiet_NaN();
  for (const SweepPoint& point : sweep.points) {
    const Eigen::Vector2d d = point.first_waypoint - start;
    if (!d.allFinite() || d.norm() < 1e-12) {
      angles.push_back(std::numeric_limits<double>::quiet_NaN());
      continue;
    }
    double angle = std::atan2(d.y(), d.x()) * 180 / std::numbers::pi;
    if (std::isfinite(previous)) angle += 360 * std::round((previous - angle) / 360);
    angles.push_back(angle);
    previous = angle;
  }
  return angles;
}

// What the panels of the sweep figure share.
struct SweepView {
  const SweepResult& sweep;
  const RenderOptions& options;
  const Style& style;
  const Canvas& canvas;
  double p_lo = 0.0;
  double p_hi = 1.0;
  std::string x_label;
  SweepLabels* drawn = nullptr;  // receives the map's names and dots as drawn (tests)

  const Scenario& s() const { return sweep.scenario; }
  Color Shade(double p) const { return Colormap(p_hi > p_lo ? (p - p_lo) / (p_hi - p_lo) : 0.5); }
  Rect TextSize(const std::string& text) const {
    return canvas.MeasureText(text, 0, 0, style.label_font, HAlign::kLeft, VAlign::kTop, true);
  }
};

// The map's axes: zoomed on the watched robot's reach circle, where the point moves (Figure 13).
Axes SweepMapAxes(const SweepView& v, const Rect& area) {
  const Scenario& s = v.s();
  const int watched = v.sweep.watched;
  const double radius =
      s.num_checkpoints() > 0 ? s.robots[watched].speed * s.checkpoints.front() : 0.0;
  Eigen::Vector2d lo = s.robots[watched].start - Eigen::Vector2d::Constant(radius);
  Eigen::Vector2d hi = s.robots[watched].start + Eigen::Vector2d::Constant(radius);
  for (const SweepPoint& point : v.sweep.points) {
    if (!point.first_waypoint.allFinite()) continue;
    lo = lo.cwiseMin(point.first_waypoint);
    hi = hi.cwiseMax(point.first_waypoint);
  }
  if (!(radius > 0)) {
    for (const Destination& d : s.destinations) {
      lo = lo.cwiseMin(d.position);
      hi = hi.cwiseMax(d.position);
    }
  }
  const double span = std::max((hi - lo).maxCoeff(), 1e-6);
  lo -= Eigen::Vector2d::Constant(0.3 * span);
  hi += Eigen::Vector2d::Constant(0.3 * span);
  return EqualScaleAxes(area, lo, hi);
}

// The dashed red arrow of a jump on the map, from the waypoint before it to the one after.
void DrawJumpArrow(const SweepView& v, const Axes& map, const SweepJump& jump) {
  const Eigen::Vector2d a = map.ToScreen(jump.before);
  const Eigen::Vector2d b = map.ToScreen(jump.after);
  if (!((b - a).norm() > 14)) return;
  cairo_t* cr = v.canvas.cr();
  const double dash[] = {5.0, 3.0};
  cairo_set_dash(cr, dash, 2, 0);
  cairo_set_line_width(cr, 1.6);
  v.canvas.SetColor(v.style.alert);
  StrokeLine(v.canvas, a, b - (b - a).normalized() * 9);
  cairo_set_dash(cr, nullptr, 0, 0);
  DrawArrowHead(v.canvas, b - (b - a).normalized() * 2, b - a, 10, v.style.alert);
}

// Where the line from `start` towards `c` leaves `area` (inset): a destination outside the view
// is drawn there as an arrow.
Eigen::Vector2d EdgePoint(const Rect& area, const Eigen::Vector2d& start,
                          const Eigen::Vector2d& c) {
  const Eigen::Vector2d dir = c - start;
  double t = 1.0;
  constexpr double kInset = 14;
  if (dir.x() != 0) {
    t = std::min(t,
                 ((dir.x() > 0 ? area.right() - kInset : area.x + kInset) - start.x()) / dir.x());
  }
  if (dir.y() != 0) {
    t = std::min(t,
                 ((dir.y() > 0 ? area.bottom() - kInset : area.y + kInset) - start.y()) / dir.y());
  }
  return start + std::max(t, 0.0) * dir;
}

double BoxDistance(const Rect& box, const Eigen::Vector2d& p) {
  const double dx = std::max({box.x - p.x(), 0.0, p.x() - box.right()});
  const double dy = std::max({box.y - p.y(), 0.0, p.y() - box.bottom()});
  return std::hypot(dx, dy);
}

// Destinations, named; one outside the view is an arrow at the edge pointing at it.
void DrawSweepDestinations(const SweepView& v, const Axes& map, const Eigen::Vector2d& start,
                           LabelPlacer* placer) {
  const Scenario& s = v.s();
  const Rect& area = map.area;
  auto in_view = [&](const Eigen::Vector2d& p) {
    return p.x() >= area.x && p.x() <= area.right() && p.y() >= area.y && p.y() <= area.bottom();
  };
  // Where each destination is marked: its marker, or the arrow at the edge pointing at it.
  std::vector<Eigen::Vector2d> marks;
  for (int j = 0; j < s.num_destinations(); ++j) {
    const Eigen::Vector2d c = map.ToScreen(s.destinations[j].position);
    marks.push_back(in_view(c) ? c : EdgePoint(area, start, c));
  }
  for (int j = 0; j < s.num_destinations(); ++j) {
    const Destination& d = s.destinations[j];
    Eigen::Vector2d c = map.ToScreen(d.position);
    if (!in_view(c)) {
      const Eigen::Vector2d dir = c - start;
      c = marks[j];
      DrawArrowHead(v.canvas, c, dir, 14, v.style.ink);
      placer->Block(Rect{c.x() - 8, c.y() - 8, 16, 16});
    }
    const bool swept = v.sweep.spec.parameter == SweepParameter::kReward && j == v.sweep.target;
    const std::string text =
        swept ? fmt::format("{}  M = {} … {}", d.name, Trimmed(v.p_lo), Trimmed(v.p_hi))
              : fmt::format("{}  M = {}", d.name, Trimmed(d.reward));
    const Rect size = v.TextSize(text);
    std::vector<Rect> candidates = {{c.x() - size.w / 2, c.y() + 10, size.w, size.h},
                                    {c.x() - size.w / 2, c.y() - 10 - size.h, size.w, size.h}};
    for (const Rect& r : AroundPoint(c, size.w, size.h, 9)) candidates.push_back(r);
    // Nearer its own marker than any other destination's, or it names the wrong one.
    auto own = [&](const Rect& box) {
      const double mine = BoxDistance(box, c);
      for (const Eigen::Vector2d& q : marks) {
        if ((q - c).norm() > 4.0 && BoxDistance(box, q) <= mine) return false;
      }
      return true;
    };
    const Rect box = placer->Place(candidates, area, own);
    v.canvas.DrawText(text, box.x, box.y, v.style.label_font, v.style.ink, HAlign::kLeft,
                      VAlign::kTop, true);
    if (v.drawn != nullptr) v.drawn->names.push_back({text, box, c});
  }
}

// Left: the map with the reach circle, starts, destinations and the waypoints.
void DrawSweepMap(const SweepView& v, const Axes& map) {
  const Scenario& s = v.s();
  const int watched = v.sweep.watched;
  cairo_t* cr = v.canvas.cr();
  const double radius =
      s.num_checkpoints() > 0 ? s.robots[watched].speed * s.checkpoints.front() : 0.0;
  const Eigen::Vector2d start = map.ToScreen(s.robots[watched].start);
  if (v.options.show_reach_circles && radius > 0) {
    cairo_new_sub_path(cr);
    cairo_arc(cr, start.x(), start.y(), radius * map.XScale(), 0, 2 * std::numbers::pi);
    cairo_set_line_width(cr, 1.2);
    v.canvas.SetColor(RobotColor(watched).WithAlpha(0.7));
    cairo_stroke(cr);
  }
  LabelPlacer placer;
  for (const Destination& d : s.destinations) {
    const Eigen::Vector2d c = map.ToScreen(d.position);
    DrawDestinationMarker(v.canvas, v.style, c, 6);
    placer.Block(Rect{c.x() - 7, c.y() - 7, 14, 14});
  }
  for (const StartMarker& marker : SweepStartMarkers(v.sweep, map)) {
    DrawStartMarker(v.canvas, v.style, marker);
    placer.Block(Rect{marker.centre.x() - 7, marker.centre.y() - 7, 14, 14});
  }
  for (const SweepJump& jump : v.sweep.jumps) DrawJumpArrow(v, map, jump);
  // The waypoints are blocked for the names (issue 21: at column size "d1  M = 10" sat on them).
  for (const SweepPoint& point : v.sweep.points) {
    if (!point.first_waypoint.allFinite()) continue;
    const Eigen::Vector2d c = map.ToScreen(point.first_waypoint);
    FillCircle(v.canvas, c, kSweepDot, v.Shade(point.parameter), v.style.ink.WithAlpha(0.6), 0.6);
    const double r = kSweepDot + 0.6;
    placer.Block(Rect{c.x() - r, c.y() - r, 2 * r, 2 * r});
    if (v.drawn != nullptr) v.drawn->dots.push_back(c);
  }
  DrawSweepDestinations(v, map, start, &placer);
  // Named the watched robot first (it is drawn last).
  const std::vector<StartMarker> markers = SweepStartMarkers(v.sweep, map);
  for (auto marker = markers.rbegin(); marker != markers.rend(); ++marker) {
    const int i = marker->robot;
    const Eigen::Vector2d& c = marker->centre;
    if (!(c.x() >= map.area.x && c.x() <= map.area.right() && c.y() >= map.area.y &&
          c.y() <= map.area.bottom())) {
      continue;
    }
    const Rect size = v.TextSize(s.robots[i].name);
    const Rect box = placer.Place(AroundPoint(c, size.w, size.h, 8), map.area);
    if (v.drawn != nullptr) v.drawn->names.push_back({s.robots[i].name, box, c});
    v.canvas.DrawText(s.robots[i].name, box.x, box.y, v.style.label_font,
                      RobotColor(i).Mix(v.style.ink, 0.35), HAlign::kLeft, VAlign::kTop, true);
  }
}

// The legend under the figure: what each mark of the map is (issue 21: the shading, its border,
// the reach circle and the jump arrow were unexplained). The waypoints' colour scale is its
// first entry, a gradient from the first value to the last. `compact`: short labels.
std::vector<LegendEntry> SweepLegend(const SweepView& v, bool shading, bool compact) {
  const Scenario& s = v.s();
  const int watched = v.sweep.watched;
  const Style& style = v.style;
  std::vector<LegendEntry> legend;
  legend.push_back(
      {[&style](const Canvas& c, double x, double y) {
         cairo_pattern_t* gradient = cairo_pattern_create_linear(x, 0, x + style.sample_width, 0);
         for (int k = 0; k <= 8; ++k) {
           const Color color = Colormap(k / 8.0);
           cairo_pattern_add_color_stop_rgb(gradient, k / 8.0, color.r, color.g, color.b);
         }
         cairo_rectangle(c.cr(), x, y + 2, style.sample_width, style.sample_height - 4);
         cairo_set_source(c.cr(), gradient);
         cairo_fill(c.cr());
         cairo_pattern_destroy(gradient);
       },
       compact ? fmt::format("first waypoint: {} {} → {}", SweepSymbol(v.sweep), Trimmed(v.p_lo),
                             Trimmed(v.p_hi))
               : fmt::format("{}'s first waypoint, coloured by the swept value {} = {} → {}",
                             s.robots[watched].name, SweepSymbol(v.sweep), Trimmed(v.p_lo),
                             Trimmed(v.p_hi))});
  if (v.options.show_reach_circles && s.num_checkpoints() > 0) {
    legend.push_back(
        {[watched](const Canvas& c, double x, double y) {
           cairo_new_sub_path(c.cr());
           cairo_arc(c.cr(), x + 14, y + 7, 6.5, 0, 2 * std::numbers::pi);
           cairo_set_line_width(c.cr(), 1.2);
           c.SetColor(RobotColor(watched).WithAlpha(0.7));
           cairo_stroke(c.cr());
         },
         compact ? std::string("reach circle")
                 : fmt::format("reach circle until τ1 = {}", Trimmed(s.checkpoints.front()))});
  }
  if (!v.sweep.jumps.empty()) {
    legend.push_back({[&style](const Canvas& c, double x, double y) {
                        const double dash[] = {5.0, 3.0};
                        cairo_set_dash(c.cr(), dash, 2, 0);
                        cairo_set_line_width(c.cr(), 1.6);
                        c.SetColor(style.alert);
                        StrokeLine(c, {x, y + 7}, {x + 20, y + 7});
                        cairo_set_dash(c.cr(), nullptr, 0, 0);
                        DrawArrowHead(c, {x + style.sample_width, y + 7}, {1, 0}, 9, style.alert);
                      },
                      compact ? "jump" : "jump of the waypoint between two values"});
  }
  if (shading) {
    for (LegendEntry& entry : PreferenceLegend(style, s, compact)) {
      legend.push_back(std::move(entry));
    }
  }
  return legend;
}

// The legend's entries, columns and height: the full labels in as few rows as they need when
// that keeps the legend within a fifth of the figure's height, else the compact ones.
struct SweepLegendLayout {
  std::vector<LegendEntry> entries;
  int columns = 1;
  double width = 0.0;
  double height = 0.0;
};
SweepLegendLayout LayOutSweepLegend(const SweepView& v, bool shading) {
  const double width = v.canvas.width() - 2 * kSweepLegendSide;
  SweepLegendLayout best;
  for (const bool compact : {false, true}) {
    std::vector<LegendEntry> entries = SweepLegend(v, shading, compact);
    SweepLegendLayout lowest;
    for (int columns = 1; columns <= static_cast<int>(entries.size()); ++columns) {
      const double height = LegendHeight(v.canvas, entries, width, columns);
      if (columns == 1 || height < lowest.height) lowest = {{}, columns, width, height};
    }
    lowest.entries = std::move(entries);
    if (best.entries.empty() || lowest.height < best.height) best = std::move(lowest);
    if (best.height <= 0.2 * v.canvas.height()) break;
  }
  return best;
}

// One panel of values against the swept parameter; `break_at_jump` lifts the pen across the
// jump, `colour_points` colours the points by value as on the map.
Axes DrawSweepPanel(const SweepView& v, const Rect& area, const std::vector<double>& values,
                    std::string_view y_label, bool break_at_jump, bool colour_points) {
  const Canvas& canvas = v.canvas;
  cairo_t* cr = canvas.cr();
  double y_lo = std::numeric_limits<double>::infinity();
  double y_hi = -y_lo;
  for (double value : values) {
    if (std::isfinite(value)) {
      y_lo = std::min(y_lo, value);
      y_hi = std::max(y_hi, value);
    }
  }
  if (!std::isfinite(y_lo)) {
    y_lo = 0;
    y_hi = 1;
  }
  NiceRange(&y_lo, &y_hi);
  Axes axes;
  axes.area = area;
  axes.x_min = v.p_lo;
  axes.x_max = v.p_hi;
  axes.y_min = y_lo;
  axes.y_max = y_hi;
  const std::vector<double> x_ticks = NiceTicks(v.p_lo, v.p_hi, 5);
  const std::vector<double> y_ticks = NiceTicks(y_lo, y_hi, 5);
  DrawGrid(canvas, axes, x_ticks, y_ticks);
  cairo_save(cr);
  cairo_rectangle(cr, area.x, area.y, area.w, area.h);
  cairo_clip(cr);
  for (const SweepJump& jump : v.sweep.jumps) {
    const double dash[] = {3.0, 3.0};
    cairo_set_dash(cr, dash, 2, 0);
    cairo_set_line_width(cr, 1.2);
    canvas.SetColor(v.style.alert.WithAlpha(0.8));
    const double x = axes.X(jump.parameter());
    StrokeLine(canvas, {x, area.y}, {x, area.bottom()});
    cairo_set_dash(cr, nullptr, 0, 0);
  }
  cairo_set_line_width(cr, 1.6);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  canvas.SetColor(v.style.ink.WithAlpha(0.8));
  const std::vector<SweepPoint>& points = v.sweep.points;
  bool pen_down = false;
  for (std::size_t k = 0; k < values.size(); ++k) {
    if (!std::isfinite(values[k])) {
      pen_down = false;
      continue;
    }
    const double x = axes.X(points[k].parameter);
    const double y = axes.Y(values[k]);
    // A jump lies between the two neighbouring values that bracket it: lift the pen there.
    const bool across_jump =
        break_at_jump && k > 0 &&
        std::any_of(v.sweep.jumps.begin(), v.sweep.jumps.end(), [&](const SweepJump& jump) {
          return points[k - 1].parameter <= jump.low && points[k].parameter >= jump.high;
        });
    if (!pen_down || across_jump) {
      cairo_move_to(cr, x, y);
    } else {
      cairo_line_to(cr, x, y);
    }
    pen_down = true;
  }
  cairo_stroke(cr);
  for (std::size_t k = 0; k < values.size(); ++k) {
    if (!std::isfinite(values[k])) continue;
    const Eigen::Vector2d c(axes.X(points[k].parameter), axes.Y(values[k]));
    FillCircle(canvas, c, 3.2, colour_points ? v.Shade(points[k].parameter) : v.style.ink,
               v.style.ink.WithAlpha(0.6), colour_points ? 0.6 : 0.0);
  }
  cairo_restore(cr);
  DrawFrame(canvas, axes, x_ticks, y_ticks, v.x_label, y_label);
  return axes;
}

// "jump at p ≈ 0.653" in a corner beside the jump line that no point of the curve (nor another
// jump's label) covers.
void DrawJumpLabel(const SweepView& v, const Axes& angle_axes, const SweepJump& jump,
                   LabelPlacer& corners) {
  const double jump_at = jump.parameter();
  const Rect& area = angle_axes.area;
  std::string text = fmt::format("jump at {} ≈ {:.3f}", SweepSymbol(v.sweep), jump_at);
  if (v.TextSize(text).w + 8 > 0.45 * area.w) {
    text = fmt::format("{} ≈ {:.3f}", SweepSymbol(v.sweep), jump_at);
  }
  const Rect size = v.TextSize(text);
  const double w = size.w + 8;
  const double h = size.h + 4;
  const double x = angle_axes.X(jump_at);
  const Rect& panel = angle_axes.area;
  Rect box = corners.Place({{x + 6, panel.y + 6, w, h},
                            {x - 6 - w, panel.y + 6, w, h},
                            {x + 6, panel.bottom() - 6 - h, w, h},
                            {x - 6 - w, panel.bottom() - 6 - h, w, h},
                            {x + 6, panel.y + (panel.h - h) / 2, w, h},
                            {x - 6 - w, panel.y + (panel.h - h) / 2, w, h}},
                           panel);
  // On the panel, even when both sides of the jump line are too narrow for it.
  box.x = std::clamp(box.x, panel.x, std::max(panel.x, panel.right() - box.w));
  v.canvas.DrawLabel(text, box, v.style.label_font, HexColor("#b01c1c"),
                     v.style.alert.WithAlpha(0.8));
}

// The value axis' label: narrow figures (a journal column) get the short one (the long ones ran
// off the panels).
std::string SweepValueLabel(const SweepResult& sweep, bool narrow) {
  if (!narrow) return SweepAxisLabel(sweep);
  return sweep.spec.parameter == SweepParameter::kSurvival ||
                 sweep.spec.parameter == SweepParameter::kFailureRate
             ? fmt::format("{} of {}", SweepSymbol(sweep), sweep.scenario.robots[sweep.target].name)
             : SweepSymbol(sweep);
}

// Left: the map, framed.
void DrawSweepLeft(const SweepView& v, const Rect& map_area, bool shading) {
  const Scenario& s = v.s();
  const Canvas& canvas = v.canvas;
  const Axes map = SweepMapAxes(v, map_area);
  const std::vector<double> mx_ticks = NiceTicks(map.x_min, map.x_max, 6);
  const std::vector<double> my_ticks = NiceTicks(map.y_min, map.y_max, 6);
  if (shading) DrawPreferenceShading(canvas, v.style, map, s);
  DrawGrid(canvas, map, mx_ticks, my_ticks);
  cairo_t* cr = canvas.cr();
  cairo_save(cr);
  cairo_rectangle(cr, map_area.x, map_area.y, map_area.w, map_area.h);
  cairo_clip(cr);
  DrawSweepMap(v, map);
  cairo_restore(cr);
  DrawFrame(canvas, map, mx_ticks, my_ticks, "x", "y");
}

// Right: expected reward (top) and the waypoint's angle (bottom) against the value, the jumps
// labelled.
void DrawSweepRight(const SweepView& v, double map_width, double bottom_of_panels, bool narrow) {
  const SweepResult& sweep = v.sweep;
  const Margins& m = v.style.sweep;
  constexpr double kPanelGap = 58;  // between the panels, for the upper one's axis labels
  const double right_x = map_width + 64;
  const double right_w = v.canvas.width() - right_x - 24;
  const double panel_h = (bottom_of_panels - m.top - kPanelGap) / 2.0;
  const Rect top{right_x, m.top, right_w, panel_h};
  const Rect bottom{right_x, m.top + panel_h + kPanelGap, right_w, panel_h};
  std::vector<double> rewards;
  for (const SweepPoint& point : sweep.points) rewards.push_back(point.expected_reward);
  DrawSweepPanel(v, top, rewards, narrow ? "reward" : "expected reward", false, false);
  const std::vector<double> angles = WaypointAngles(sweep);
  const Axes angle_axes = DrawSweepPanel(
      v, bottom, angles,
      narrow ? std::string("angle (°)")
             : fmt::format("{}'s first waypoint: angle (°)", v.s().robots[sweep.watched].name),
      true, true);
  LabelPlacer corners;
  for (std::size_t k = 0; k < angles.size(); ++k) {
    if (!std::isfinite(angles[k])) continue;
    corners.Block(
        {angle_axes.X(sweep.points[k].parameter) - 5, angle_axes.Y(angles[k]) - 5, 10, 10});
  }
  for (const SweepJump& jump : sweep.jumps) DrawJumpLabel(v, angle_axes, jump, corners);
}

void DrawSweepTitle(const SweepView& v) {
  const SweepResult& sweep = v.sweep;
  const Scenario& s = v.s();
  std::vector<std::string> jumps_at;
  for (const SweepJump& jump : sweep.jumps)
    jumps_at.push_back(fmt::format("{:.4f}", jump.parameter()));
  DrawTitle(v.canvas, v.style,
            TitleText(v.options, fmt::format("{}: sweeping {}", s.name.empty() ? "sweep" : s.name,
                                             SweepAxisLabel(sweep))),
            fmt::format("{} values; {}'s first waypoint {}", sweep.points.size(),
                        s.robots[sweep.watched].name,
                        !jumps_at.empty() ? fmt::format("jumps at {}", fmt::join(jumps_at, ", "))
                        : HasFirstWaypoint(sweep) ? "moves without a jump"
                                                  : "does not exist (no decision at time 0)"));
}

}  // namespace

std::vector<StartMarker> SweepStartMarkers(const SweepResult& sweep, const Axes& map) {
  // The swept robot's start is drawn too when it is a robot that is swept.
  std::vector<int> robots = {sweep.watched};
  if ((sweep.spec.parameter == SweepParameter::kSurvival ||
       sweep.spec.parameter == SweepParameter::kFailureRate) &&
      sweep.target != sweep.watched) {
    robots.insert(robots.begin(), sweep.target);
  }
  return StartMarkers(sweep.scenario, robots, map, 6.5);
}

void DrawSweepFigure(const Canvas& canvas, const SweepResult& sweep, const RenderOptions& options,
                     SweepLabels* drawn) {
  const Style style = FigureStyle(options);
  const bool narrow = canvas.width() < 640;
  const SweepView v{sweep,
                    options,
                    style,
                    canvas,
                    sweep.points.front().parameter,
                    sweep.points.back().parameter,
                    SweepValueLabel(sweep, narrow),
                    drawn};
  if (drawn != nullptr) *drawn = {};
  // A reward sweep moves the hyperbola itself: no single shading is right then.
  const bool shading = options.show_hyperbola && sweep.scenario.num_destinations() >= 2 &&
                       sweep.spec.parameter != SweepParameter::kReward;
  // Under the map and the panels, across the figure: the legend.
  const SweepLegendLayout legend = LayOutSweepLegend(v, shading);
  const double legend_y = canvas.height() - 8 - legend.height;
  const double bottom = legend_y - kSweepAxisRoom;  // of the map and the lower panel
  const Margins& m = style.sweep;
  const double map_width = std::floor(canvas.width() * 0.5);
  const Rect map_area{m.left, m.top, map_width - m.left - m.right, bottom - m.top};
  if (drawn != nullptr) {
    drawn->map = map_area;
    drawn->dot_radius = kSweepDot;
  }
  DrawSweepLeft(v, map_area, shading);
  DrawSweepRight(v, map_width, bottom, narrow);
  const Rect box =
      DrawLegend(canvas, legend.entries, kSweepLegendSide, legend_y, legend.width, legend.columns);
  if (drawn != nullptr) {
    drawn->legend.box = box;
    for (const LegendEntry& entry : legend.entries) drawn->legend.labels.push_back(entry.label);
  }
  DrawSweepTitle(v);
}

}  // namespace hedge::internal

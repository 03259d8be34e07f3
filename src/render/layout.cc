#include "render/layout.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace hedge::internal {

Style FigureStyle(const RenderOptions& options) {
  Style style;
  if (options.title && options.title->empty()) {
    // Only the top tick labels' half height above the frame.
    constexpr double kUntitledTop = 16.0;
    style.plan.top = style.convergence.top = style.sweep.top = kUntitledTop;
  }
  return style;
}

std::string TitleText(const RenderOptions& options, const std::string& fallback) {
  return options.title ? *options.title : fallback;
}

std::string Percent(double probability) {
  std::string text = fmt::format("{:.2f}", 100.0 * probability);
  if (text.back() == '0') text.pop_back();
  return text + "%";
}

std::string Trimmed(double value) { return fmt::format("{:.4g}", value); }

namespace {

// `text` centred at the top of the canvas at `size`, shrunk (to 60% at most) and then cut with
// an ellipsis so that it fits the canvas' width: narrow figures lose nothing off their edges.
Rect DrawFitted(const Canvas& canvas, std::string text, double top, double size, const Color& color,
                bool bold) {
  constexpr double kSideRoom = 8.0;
  const double room = canvas.width() - 2 * kSideRoom;
  auto width = [&](const std::string& t, double at) {
    return canvas.MeasureText(t, 0, 0, at, HAlign::kLeft, VAlign::kTop, bold).w;
  };
  const double natural = width(text, size);
  if (natural > room) size *= std::max(0.6, room / natural);
  while (text.size() > 1 && width(text, size) > room) {
    // Drop whole UTF-8 characters (and a trailing ellipsis) from the end.
    if (text.size() >= 3 && text.compare(text.size() - 3, 3, "…") == 0)
      text.resize(text.size() - 3);
    do {
      text.pop_back();
    } while (!text.empty() && (static_cast<unsigned char>(text.back()) & 0xC0) == 0x80);
    if (!text.empty()) text.pop_back();
    text += "…";
  }
  return canvas.DrawText(text, canvas.width() / 2.0, top, size, color, HAlign::kCenter,
                         VAlign::kTop, bold);
}

}  // namespace

double DrawTitle(const Canvas& canvas, const Style& style, const std::string& title,
                 const std::string& subtitle) {
  if (title.empty()) return 0.0;
  double bottom =
      DrawFitted(canvas, title, style.title_top, style.title_font, style.ink, true).bottom();
  if (!subtitle.empty()) {
    bottom = DrawFitted(canvas, subtitle, style.subtitle_top, style.label_font, style.muted, false)
                 .bottom();
  }
  return bottom;
}

void DrawDestinationMarker(const Canvas& canvas, const Style& style, const Eigen::Vector2d& c,
                           double half) {
  cairo_t* cr = canvas.cr();
  cairo_rectangle(cr, c.x() - half, c.y() - half, 2 * half, 2 * half);
  canvas.SetColor(style.ink);
  cairo_fill_preserve(cr);
  cairo_set_line_width(cr, 1.5);
  canvas.SetColor(Color{1, 1, 1});
  cairo_stroke(cr);
}

std::vector<StartMarker> StartMarkers(const Scenario& s, const std::vector<int>& robots,
                                      const Axes& axes, double radius) {
  std::vector<StartMarker> markers;
  for (int i : robots) {
    std::vector<int> sharing;
    for (int other : robots) {
      if ((s.robots[other].start - s.robots[i].start).norm() <=
          1e-9 * (1 + s.robots[i].start.norm())) {
        sharing.push_back(other);
      }
    }
    StartMarker marker;
    marker.robot = i;
    marker.centre = axes.ToScreen(s.robots[i].start);
    marker.radius = radius;
    if (sharing.size() > 1) {
      const double slice = 2 * std::numbers::pi / static_cast<double>(sharing.size());
      const auto k =
          static_cast<double>(std::find(sharing.begin(), sharing.end(), i) - sharing.begin());
      marker.whole = false;
      marker.radius = radius + 1.5;
      marker.from_angle = k * slice;
      marker.to_angle = (k + 1) * slice;
    } else {
      marker.to_angle = 2 * std::numbers::pi;
    }
    markers.push_back(marker);
  }
  return markers;
}

void DrawStartMarker(const Canvas& canvas, const Style& style, const StartMarker& marker) {
  const Eigen::Vector2d& c = marker.centre;
  if (marker.whole) {
    FillCircle(canvas, c, marker.radius, RobotColor(marker.robot), style.ink, 1.5);
    return;
  }
  // Cairo's angles run clockwise on the page from the x axis.
  cairo_t* cr = canvas.cr();
  cairo_new_path(cr);
  cairo_move_to(cr, c.x(), c.y());
  cairo_arc(cr, c.x(), c.y(), marker.radius, -std::numbers::pi / 2 + marker.from_angle,
            -std::numbers::pi / 2 + marker.to_angle);
  cairo_close_path(cr);
  canvas.SetColor(RobotColor(marker.robot));
  cairo_fill_preserve(cr);
  cairo_set_line_width(cr, 1.5);
  canvas.SetColor(style.ink);
  cairo_stroke(cr);
}

MapLayout LayOutMapAndLegend(const Canvas& canvas, const Style& style,
                             const std::vector<LegendEntry>& legend, const Eigen::Vector2d& data,
                             int force_columns) {
  // Wide missions like the thesis' gain a third from putting the legend under the map.
  constexpr double kLegendGap = 18.0;      // between the map and a legend beside it
  constexpr double kBottomGap = 8.0;       // under a legend under the map
  constexpr double kMinUnderHeight = 120;  // a map squeezed flatter than this is no use
  const Margins& m = style.plan;
  const double w = canvas.width();
  const double h = canvas.height();
  const double side_width = std::clamp(0.3 * w, 200.0, 340.0);
  const Rect side{m.left, m.top, w - m.left - side_width - kLegendGap - 16, h - m.top - m.bottom};
  const int columns = force_columns > 0 ? force_columns : (w >= 800 ? 3 : 2);
  const double under_width = w - m.left - m.right;
  const double under_height = LegendHeight(canvas, legend, under_width, columns);
  const Rect under{m.left, m.top, w - m.left - m.right,
                   h - m.top - m.bottom - under_height - (kBottomGap - 2)};
  auto scale = [&](const Rect& r) { return std::min(r.w / data.x(), r.h / data.y()); };
  MapLayout layout;
  if (force_columns > 0 || (under.h > kMinUnderHeight && scale(under) > scale(side))) {
    layout.map = under;
    layout.legend = {under.x, h - under_height - kBottomGap, under_width, under_height};
    layout.legend_columns = columns;
  } else {
    layout.map = side;
    layout.legend = {side.right() + kLegendGap, side.y, side_width, 0.0};
    layout.legend.h = LegendHeight(canvas, legend, side_width, 1);
  }
  return layout;
}

double StartMarkerRadius(const Style& style) { return style.start_radius + 1.5; }

ArrowHeadGeometry ArrowIntoDestination(const std::vector<Eigen::Vector2d>& path,
                                       const Style& style) {
  constexpr double kGap = 3.0;      // between the tip and the destination marker's outline
  constexpr double kMinHead = 6.0;  // a shorter head does not read as an arrow
  constexpr double kClear = 1.0;    // between the head and the start marker
  ArrowHeadGeometry head;
  if (path.empty()) return head;
  const Eigen::Vector2d b = path.back();
  // Points closer than this are one: their difference has no direction worth drawing.
  constexpr double kSamePoint = 1e-9;
  for (auto it = path.rbegin() + 1; it != path.rend(); ++it) {
    const Eigen::Vector2d d = b - *it;
    if (d.norm() > kSamePoint) {
      head.direction = d.normalized();
      break;
    }
  }
  const Eigen::Vector2d& u = head.direction;
  // Going back from b along -u: where the ray leaves the destination's square, plus the gap.
  const double s0 = style.destination_half / std::max(std::abs(u.x()), std::abs(u.y())) + kGap;
  // The stretch [near, far] of that ray the start marker covers, if any.
  const Eigen::Vector2d w = b - path.front();
  const double radius = StartMarkerRadius(style) + kClear;
  const double along = w.dot(u);
  const double across_sq = std::max(0.0, w.squaredNorm() - along * along);
  double s = s0;
  head.length = style.arrow_head;
  if (across_sq < radius * radius) {
    const double half_chord = std::sqrt(radius * radius - across_sq);
    const double near = along - half_chord;
    const double far = along + half_chord;
    if (far <= s0) {
      // The start marker lies on the destination's side of the tip: the head is clear of it.
    } else if (near >= s0 + kMinHead) {
      head.length = std::min(style.arrow_head, near - s0);
    } else {
      s = far;
    }
  }
  head.tip = b - s * u;
  return head;
}

std::vector<Rect> AlongSegment(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double w,
                               double h) {
  std::vector<Rect> candidates;
  const Eigen::Vector2d d = b - a;
  const double length = d.norm();
  if (!(length > 0)) return {{a.x() - w / 2, a.y() - h / 2, w, h}};
  const Eigen::Vector2d u = d / length;
  const Eigen::Vector2d n(-u.y(), u.x());
  // Far enough from the start that the box clears the waypoint marker. Centred on the line
  // first, so that the label interrupts its own dashes, else beside it along its normal.
  const double clear = std::abs(u.x()) * w / 2 + std::abs(u.y()) * h / 2 + 6;
  const double offset = std::abs(n.x()) * w / 2 + std::abs(n.y()) * h / 2 + 3;
  for (double along : {0.0, 15.0, 30.0, 50.0, 75.0, 105.0, 140.0, 180.0}) {
    for (double side : {0.0, 1.0, -1.0}) {
      const double s = std::min(clear + along, 0.75 * length);
      const Eigen::Vector2d c = a + s * u + side * offset * n;
      candidates.push_back({c.x() - w / 2, c.y() - h / 2, w, h});
    }
  }
  return candidates;
}

double DistanceToSegment(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                         const Eigen::Vector2d& b) {
  const Eigen::Vector2d d = b - a;
  const double length_sq = d.squaredNorm();
  const double t = length_sq > 0 ? std::clamp((p - a).dot(d) / length_sq, 0.0, 1.0) : 0.0;
  return (p - (a + t * d)).norm();
}

std::vector<Rect> AroundPoint(const Eigen::Vector2d& p, double w, double h, double gap) {
  std::vector<Rect> candidates;
  const double dirs[8][2] = {{-1, -1}, {1, -1}, {-1, 1}, {1, 1}, {0, -1}, {0, 1}, {-1, 0}, {1, 0}};
  for (const auto& dir : dirs) {
    const double cx = p.x() + dir[0] * (w / 2 + gap);
    const double cy = p.y() + dir[1] * (h / 2 + gap);
    candidates.push_back({cx - w / 2, cy - h / 2, w, h});
  }
  return candidates;
}

}  // namespace hedge::internal

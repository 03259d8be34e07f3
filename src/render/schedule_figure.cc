// The schedule figures (include/hedge/render/schedule_figure.h).
#include "hedge/render/schedule_figure.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

#include "enum_names.h"
#include "render/canvas.h"
#include "render/figures.h"
#include "render/layout.h"
#include "hedge/io/atomic_file.h"

namespace hedge {
namespace {

using internal::Axes;
using internal::Canvas;
using internal::Color;
using internal::LegendEntry;
using internal::Rect;

const Color kInk = internal::HexColor("#222222");

void Title(const Canvas& canvas, const RenderOptions& options, const std::string& fallback) {
  // No title given: the figure's own, after the scenario's name (put in options.title's place
  // by RenderScheduleToString); an empty one: none.
  // Shrunk, then cut, to fit the width, as the other figures' titles (a column figure's ran
  // off both sides).
  internal::DrawTitle(canvas, internal::FigureStyle(options), options.title.value_or(fallback), "");
}

void Marker(const Canvas& canvas, double x, double y, const Color& color) {
  cairo_arc(canvas.cr(), x, y, 5.5, 0, 2 * M_PI);
  canvas.SetColor(color);
  cairo_fill_preserve(canvas.cr());
  cairo_set_line_width(canvas.cr(), 1.5);
  canvas.SetColor(kInk);
  cairo_stroke(canvas.cr());
}

LegendEntry LineEntry(const Color& color, bool dashed, std::string label) {
  return {[color, dashed](const Canvas& c, double x, double y) {
            const double dash[] = {7.0, 4.0};
            cairo_set_dash(c.cr(), dash, dashed ? 2 : 0, 0);
            cairo_set_line_width(c.cr(), 2.0);
            c.SetColor(color);
            internal::StrokeLine(c, {x, y + 7}, {x + 28, y + 7});
            cairo_set_dash(c.cr(), nullptr, 0, 0);
          },
          std::move(label)};
}

// A polyline through (x, y) pairs with a dot at each, optionally dashed.
void Curve(const Canvas& canvas, const Axes& axes,
           const std::vector<std::pair<double, double>>& points, const Color& color, bool dashed,
           bool dots) {
  cairo_t* cr = canvas.cr();
  const double dash[] = {7.0, 4.0};
  cairo_set_dash(cr, dash, dashed ? 2 : 0, 0);
  cairo_set_line_width(cr, 2.0);
  canvas.SetColor(color);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double x = axes.X(points[i].first), y = axes.Y(points[i].second);
    if (i == 0)
      cairo_move_to(cr, x, y);
    else
      cairo_line_to(cr, x, y);
  }
  cairo_stroke(cr);
  cairo_set_dash(cr, nullptr, 0, 0);
  if (!dots) return;
  for (const auto& [px, py] : points) {
    cairo_arc(cr, axes.X(px), axes.Y(py), 3.5, 0, 2 * M_PI);
    cairo_fill(cr);
  }
}

// What a test reads off the legend as drawn.
void Record(const Rect& box, const std::vector<LegendEntry>& legend, internal::DrawnLegend* drawn) {
  if (drawn == nullptr) return;
  drawn->box = box;
  drawn->labels.clear();
  for (const LegendEntry& entry : legend) drawn->labels.push_back(entry.label);
}

// In the canvas' own units: with font_scale 0.5 a 240 x 180 pt figure is laid out at 480 x 360
// (laying out at options.width, in points, drew a column figure off its top).
Rect PlotArea(const Canvas& canvas, double legend_height) {
  return {84, 60, canvas.width() - 84 - 30.0, canvas.height() - 60 - 62.0 - legend_height};
}

void DrawValueByCount(const Canvas& canvas, const ScheduleOptimizer::Result& result,
                      const RenderOptions& options, internal::DrawnLegend* drawn) {
  std::vector<std::pair<double, double>> best, even, net;
  bool has_cost = false;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const ScheduleCount& row : result.by_count) {
    best.push_back({row.count, row.best.expected_reward});
    even.push_back({row.count, row.evenly_spaced.expected_reward});
    net.push_back({row.count, row.net_reward});
    if (row.net_reward != row.best.expected_reward) has_cost = true;
  }
  for (const auto* series : {&best, &even, &net}) {
    if (series == &net && !has_cost) continue;
    for (const auto& p : *series) lo = std::min(lo, p.second), hi = std::max(hi, p.second);
  }
  internal::NiceRange(&lo, &hi);
  const Color optimal = internal::RobotColor(0), spaced = internal::RobotColor(1),
              netc = internal::RobotColor(2);
  std::vector<LegendEntry> legend = {LineEntry(optimal, false, "best schedule E*_K"),
                                     LineEntry(spaced, true, "K evenly spaced checkpoints")};
  if (has_cost) legend.push_back(LineEntry(netc, false, "net: E*_K - cost (K - 1)"));
  const double legend_width = canvas.width() - 84 - 30.0;
  // As many columns as entries (three empty-handed columns wrapped two entries to three lines).
  const int columns = static_cast<int>(legend.size());
  const double legend_height = internal::LegendHeight(canvas, legend, legend_width, columns) + 12;
  Axes axes;
  axes.area = PlotArea(canvas, legend_height);
  axes.x_min = 0.5;
  axes.x_max = best.back().first + 0.5;
  axes.y_min = lo;
  axes.y_max = hi;
  std::vector<double> x_ticks;
  for (const auto& p : best) x_ticks.push_back(p.first);
  const std::vector<double> y_ticks = internal::NiceTicks(lo, hi, 8);
  internal::DrawGrid(canvas, axes, x_ticks, y_ticks);
  Curve(canvas, axes, even, spaced, true, true);
  if (has_cost) Curve(canvas, axes, net, netc, false, true);
  Curve(canvas, axes, best, optimal, false, true);
  for (const ScheduleCount& row : result.by_count) {
    if (row.count != result.best_count) continue;
    Marker(canvas, axes.X(row.count), axes.Y(has_cost ? row.net_reward : row.best.expected_reward),
           has_cost ? netc : optimal);
  }
  internal::DrawFrame(canvas, axes, x_ticks, y_ticks,
                      "number of checkpoints K (the last at H included)", "expected reward");
  Record(internal::DrawLegend(canvas, legend, axes.area.x, axes.area.bottom() + 50, legend_width,
                              columns),
         legend, drawn);
  Title(canvas, options,
        fmt::format("The value of communication: best count {}", result.best_count));
}

void DrawLandscape(const Canvas& canvas, const ScheduleOptimizer::Result& result,
                   const RenderOptions& options, internal::DrawnLegend* drawn) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto& p : result.landscape) lo = std::min(lo, p.second), hi = std::max(hi, p.second);
  internal::NiceRange(&lo, &hi);
  const Color curve = internal::RobotColor(0), mark = internal::RobotColor(1);
  std::vector<LegendEntry> legend = {
      LineEntry(curve, false, "E*(τ1): planned expected reward with checkpoints (τ1, H)"),
      {[mark](const Canvas& c, double x, double y) { Marker(c, x + 14, y + 7, mark); },
       fmt::format("best: τ1 = {:.4f}, E* = {:.6f}", result.best.checkpoints.front(),
                   result.best.expected_reward)}};
  const double legend_width = canvas.width() - 84 - 30.0;
  const double legend_height = internal::LegendHeight(canvas, legend, legend_width, 1) + 12;
  Axes axes;
  axes.area = PlotArea(canvas, legend_height);
  axes.x_min = 0;
  axes.x_max = result.horizon;
  axes.y_min = lo;
  axes.y_max = hi;
  const std::vector<double> x_ticks = internal::NiceTicks(0, result.horizon, 10);
  const std::vector<double> y_ticks = internal::NiceTicks(lo, hi, 8);
  internal::DrawGrid(canvas, axes, x_ticks, y_ticks);
  cairo_save(canvas.cr());
  cairo_rectangle(canvas.cr(), axes.area.x, axes.area.y, axes.area.w, axes.area.h);
  cairo_clip(canvas.cr());
  Curve(canvas, axes, result.landscape, curve, false, false);
  cairo_restore(canvas.cr());
  if (result.given && result.given->checkpoints.size() == 2) {
    const double x = axes.X(result.given->checkpoints.front());
    const double dash[] = {4.0, 4.0};
    cairo_set_dash(canvas.cr(), dash, 2, 0);
    cairo_set_line_width(canvas.cr(), 1.2);
    canvas.SetColor(kInk.WithAlpha(0.6));
    internal::StrokeLine(canvas, {x, axes.area.y}, {x, axes.area.bottom()});
    cairo_set_dash(canvas.cr(), nullptr, 0, 0);
    // At the foot of the line: at its top it ran into the optimum's marker.
    canvas.DrawText("scenario's own", x + 4, axes.area.bottom() - 6, internal::kTickFont, kInk);
  }
  Marker(canvas, axes.X(result.best.checkpoints.front()), axes.Y(result.best.expected_reward),
         mark);
  internal::DrawFrame(canvas, axes, x_ticks, y_ticks,
                      fmt::format("first checkpoint τ1 (H = {:g})", result.horizon),
                      "E*: planned expected reward");
  Record(
      internal::DrawLegend(canvas, legend, axes.area.x, axes.area.bottom() + 50, legend_width, 1),
      legend, drawn);
  Title(canvas, options, "When to communicate: one free checkpoint");
}

void DrawHeatMap(const Canvas& canvas, const ScheduleOptimizer::Result& result,
                 const RenderOptions& options, internal::DrawnLegend* drawn) {
  const ScheduleOptimizer::HeatMap& map = result.heat_map;
  const int n = static_cast<int>(map.tau.size());
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (double v : map.value) {
    if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  }
  if (!(hi > lo)) hi = lo + 1;
  const double bar = 90;  // colour bar and its labels on the right
  const double side = std::min(canvas.width() - 84 - 30.0 - bar, canvas.height() - 60 - 70.0);
  Axes axes;
  axes.area = {84, 60, side, side};
  axes.x_min = 0;
  axes.x_max = result.horizon;
  axes.y_min = 0;
  axes.y_max = result.horizon;
  const std::vector<double> ticks = internal::NiceTicks(0, result.horizon, 8);
  internal::DrawGrid(canvas, axes, ticks, ticks);
  // Cells centred on the grid points, half a step wide on each side.
  const double step = n > 1 ? map.tau[1] - map.tau[0] : result.horizon;
  cairo_save(canvas.cr());
  cairo_rectangle(canvas.cr(), axes.area.x, axes.area.y, axes.area.w, axes.area.h);
  cairo_clip(canvas.cr());
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const double v = map.value[static_cast<std::size_t>(i) * n + j];
      if (!std::isfinite(v)) continue;
      const double x0 = axes.X(map.tau[i] - step / 2), x1 = axes.X(map.tau[i] + step / 2);
      const double y0 = axes.Y(map.tau[j] + step / 2), y1 = axes.Y(map.tau[j] - step / 2);
      canvas.SetColor(internal::Colormap((v - lo) / (hi - lo)));
      cairo_rectangle(canvas.cr(), x0, y0, x1 - x0 + 0.5, y1 - y0 + 0.5);
      cairo_fill(canvas.cr());
    }
  }
  cairo_restore(canvas.cr());
  if (result.given && result.given->checkpoints.size() == 3) {
    const double x = axes.X(result.given->checkpoints[0]), y = axes.Y(result.given->checkpoints[1]);
    cairo_set_line_width(canvas.cr(), 2.0);
    canvas.SetColor(internal::HexColor("#ffffff"));
    internal::StrokeLine(canvas, {x - 6, y - 6}, {x + 6, y + 6});
    internal::StrokeLine(canvas, {x - 6, y + 6}, {x + 6, y - 6});
    canvas.DrawText("scenario's own", x + 8, y - 8, internal::kTickFont,
                    internal::HexColor("#ffffff"));
  }
  Marker(canvas, axes.X(result.best.checkpoints[0]), axes.Y(result.best.checkpoints[1]),
         internal::HexColor("#ff4040"));
  canvas.DrawText(fmt::format("best ({:.3f}, {:.3f}): {:.5f}", result.best.checkpoints[0],
                              result.best.checkpoints[1], result.best.expected_reward),
                  axes.area.right() - 10, axes.area.bottom() - 14, internal::kLabelFont, kInk,
                  internal::HAlign::kRight);  // in the empty half below the diagonal
  internal::DrawFrame(canvas, axes, ticks, ticks, "first checkpoint τ1", "second checkpoint τ2");
  // Colour bar.
  const Rect strip{axes.area.right() + 24, axes.area.y, 18, axes.area.h};
  for (int p = 0; p < static_cast<int>(strip.h); ++p) {
    canvas.SetColor(internal::Colormap(1.0 - p / strip.h));
    cairo_rectangle(canvas.cr(), strip.x, strip.y + p, strip.w, 1.5);
    cairo_fill(canvas.cr());
  }
  // The colour bar is this figure's legend: its box holds the strip and its three texts.
  Rect key = strip;
  const std::pair<std::string, Rect> texts[] = {
      {fmt::format("{:.4f}", hi), canvas.DrawText(fmt::format("{:.4f}", hi), strip.right() + 4,
                                                  strip.y + 10, internal::kTickFont, kInk)},
      {fmt::format("{:.4f}", lo), canvas.DrawText(fmt::format("{:.4f}", lo), strip.right() + 4,
                                                  strip.bottom(), internal::kTickFont, kInk)},
      {"E*", canvas.DrawText("E*", strip.x, strip.y - 8, internal::kLabelFont, kInk)}};
  for (const auto& [text, box] : texts) key = key.Union(box);
  if (drawn != nullptr) {
    drawn->box = key;
    drawn->labels.clear();
    for (const auto& [text, box] : texts) drawn->labels.push_back(text);
  }
  Title(canvas, options,
        fmt::format("When to communicate: two free checkpoints (H = {:g})", result.horizon));
}

}  // namespace

namespace internal {
void DrawScheduleFigure(const Canvas& canvas, const ScheduleOptimizer::Result& result,
                        ScheduleFigure figure, const RenderOptions& options, DrawnLegend* legend) {
  switch (figure) {
    case ScheduleFigure::kValueByCount:
      DrawValueByCount(canvas, result, options, legend);
      break;
    case ScheduleFigure::kLandscape:
      DrawLandscape(canvas, result, options, legend);
      break;
    case ScheduleFigure::kHeatMap:
      DrawHeatMap(canvas, result, options, legend);
      break;
  }
}
}  // namespace internal

namespace {
constexpr internal::EnumNames<ScheduleFigure, 3> kScheduleFigureNames = {{
    {ScheduleFigure::kValueByCount, "value_by_count"},
    {ScheduleFigure::kLandscape, "landscape"},
    {ScheduleFigure::kHeatMap, "heat_map"},
}};
static_assert(internal::IsCompleteTable(kScheduleFigureNames));
}  // namespace

std::string_view ToString(ScheduleFigure figure) {
  return internal::NameOf(kScheduleFigureNames, figure);
}

ScheduleFigure ParseScheduleFigure(std::string_view text) {
  return internal::ParseName(kScheduleFigureNames, "schedule figure", text);
}

std::string RenderScheduleToString(const ScheduleOptimizer::Result& result, ScheduleFigure figure,
                                   const RenderOptions& given, ImageFormat format,
                                   const std::string& scenario_name) {
  RenderOptions options = given;
  if (!options.title && !scenario_name.empty()) {
    std::string fallback;
    switch (figure) {
      case ScheduleFigure::kValueByCount:
        fallback = fmt::format("The value of communication: best count {}", result.best_count);
        break;
      case ScheduleFigure::kLandscape:
        fallback = "When to communicate: one free checkpoint";
        break;
      case ScheduleFigure::kHeatMap:
        fallback =
            fmt::format("When to communicate: two free checkpoints (H = {:g})", result.horizon);
        break;
    }
    options.title = scenario_name + ": " + fallback;
  }
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("RenderOptions: " + why);
  switch (figure) {
    case ScheduleFigure::kValueByCount:
      if (result.by_count.empty()) throw std::invalid_argument("RenderSchedule: no per-count rows");
      break;
    case ScheduleFigure::kLandscape:
      if (result.landscape.size() < 2 || result.best.checkpoints.size() != 2) {
        throw std::invalid_argument("RenderSchedule: the landscape needs a K = 2 result");
      }
      break;
    case ScheduleFigure::kHeatMap:
      if (result.heat_map.tau.size() < 2 || result.best.checkpoints.size() != 3) {
        throw std::invalid_argument(
            "RenderSchedule: the heat map needs a K = 3 result with a grid");
      }
      break;
  }
  Canvas canvas(format, options.width, options.height);
  if (options.font_scale != 1.0) canvas.Scale(options.font_scale);
  internal::DrawScheduleFigure(canvas, result, figure, options);
  return canvas.Finish();
}

void RenderSchedule(const ScheduleOptimizer::Result& result, ScheduleFigure figure,
                    const RenderOptions& options, const std::string& path,
                    const std::string& scenario_name) {
  const ImageFormat format = ImageFormatFromPath(path);
  WriteFileAtomically(path, RenderScheduleToString(result, figure, options, format, scenario_name));
}

}  // namespace hedge

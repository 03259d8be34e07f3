#include "render/preference_shading.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "analysis/preference_region.h"

namespace hedge::internal {
namespace {

// The indifference curve's stroke.
constexpr double kBoundaryDash[] = {7.0, 4.0};
constexpr double kBoundaryWidth = 1.3;
const Color kBoundaryColor{0.3, 0.3, 0.3, 0.8};

double ShadingSpeed(const Scenario& scenario) {
  return scenario.robots.empty() ? 1.0 : scenario.robots[0].speed;
}

void StrokeBoundaryStyle(const Canvas& canvas) {
  cairo_set_dash(canvas.cr(), kBoundaryDash, 2, 0);
  cairo_set_line_width(canvas.cr(), kBoundaryWidth);
  canvas.SetColor(kBoundaryColor);
}

// The exact two-destination picture: d1's tint everywhere, d2's inside the hyperbola branch.
void DrawHyperbola(const Canvas& canvas, const Axes& axes, const Scenario& scenario) {
  const Eigen::Vector2d centre((axes.x_min + axes.x_max) / 2, (axes.y_min + axes.y_max) / 2);
  const double radius =
      Eigen::Vector2d(axes.x_max - axes.x_min, axes.y_max - axes.y_min).norm() / 2;
  const PreferenceRegion region =
      SecondDestinationRegion(scenario, ShadingSpeed(scenario), centre, radius);
  using Kind = PreferenceRegion::Kind;
  cairo_t* cr = canvas.cr();
  canvas.SetColor(RegionTint(region.kind == Kind::kSecondEverywhere ? 1 : 0));
  cairo_paint(cr);
  if (region.kind != Kind::kSplit) return;
  auto trace = [&](const std::vector<Eigen::Vector2d>& points) {
    for (const Eigen::Vector2d& p : points) {
      const Eigen::Vector2d s = axes.ToScreen(p);
      cairo_line_to(cr, s.x(), s.y());
    }
  };
  // The d2 region over white, so that its tint does not mix with d1's.
  cairo_new_path(cr);
  trace(region.boundary);
  trace(region.far_side);
  cairo_close_path(cr);
  canvas.SetColor(Color{1, 1, 1});
  cairo_fill_preserve(cr);
  canvas.SetColor(RegionTint(1));
  cairo_fill(cr);
  cairo_new_path(cr);
  trace(region.boundary);
  StrokeBoundaryStyle(canvas);
  cairo_stroke(cr);
}

// More than two destinations: every unit cell of the area tinted by the destination preferred
// at its centre (analysis::PreferenceGrid), the cells where the preference changes darkened
// into a boundary line. An image, so SVG and PDF stay small.
void DrawPreferenceRaster(const Canvas& canvas, const Axes& axes, const Scenario& scenario) {
  const int columns = std::max(1, static_cast<int>(std::ceil(axes.area.w)));
  const int rows = std::max(1, static_cast<int>(std::ceil(axes.area.h)));
  const std::vector<int> grid =
      PreferenceGrid(scenario, ShadingSpeed(scenario), {axes.x_min, axes.y_min},
                     {axes.x_max, axes.y_max}, columns, rows);
  cairo_surface_t* image = cairo_image_surface_create(CAIRO_FORMAT_RGB24, columns, rows);
  cairo_surface_flush(image);
  unsigned char* data = cairo_image_surface_get_data(image);
  const int stride = cairo_image_surface_get_stride(image);
  auto at = [&](int c, int r) { return grid[static_cast<std::size_t>(r) * columns + c]; };
  const Color white{1, 1, 1};
  for (int r = 0; r < rows; ++r) {
    // Image rows run down the screen, grid rows up the plane.
    const int g = rows - 1 - r;
    auto* row = reinterpret_cast<std::uint32_t*>(data + static_cast<std::ptrdiff_t>(r) * stride);
    for (int c = 0; c < columns; ++c) {
      const int j = at(c, g);
      const bool edge =
          (c + 1 < columns && at(c + 1, g) != j) || (g + 1 < rows && at(c, g + 1) != j);
      const Color tint = RegionTint(j);
      Color pixel = white.Mix(tint.WithAlpha(1), tint.a);
      if (edge) pixel = pixel.Mix(kBoundaryColor.WithAlpha(1), 0.6);
      auto channel = [](double v) { return static_cast<std::uint32_t>(std::lround(255 * v)); };
      row[c] = (channel(pixel.r) << 16) | (channel(pixel.g) << 8) | channel(pixel.b);
    }
  }
  cairo_surface_mark_dirty(image);
  cairo_t* cr = canvas.cr();
  cairo_translate(cr, axes.area.x, axes.area.y);
  cairo_scale(cr, axes.area.w / columns, axes.area.h / rows);
  cairo_set_source_surface(cr, image, 0, 0);
  cairo_pattern_set_filter(cairo_get_source(cr), CAIRO_FILTER_NEAREST);
  cairo_paint(cr);
  cairo_surface_destroy(image);
}

}  // namespace

Color RegionTint(int destination) {
  // Purple where a lone robot prefers d1, green for d2 (thesis Figure 13), then distinct hues.
  static const char* const kTints[] = {"#8e6bbf", "#4caf50", "#e69f00", "#56b4e9",
                                       "#cc79a7", "#d55e00", "#999999", "#0072b2"};
  return HexColor(kTints[static_cast<std::size_t>(destination) % std::size(kTints)], 0.16);
}

void DrawPreferenceShading(const Canvas& canvas, const Style& /*style*/, const Axes& axes,
                           const Scenario& scenario) {
  cairo_t* cr = canvas.cr();
  cairo_save(cr);
  cairo_rectangle(cr, axes.area.x, axes.area.y, axes.area.w, axes.area.h);
  cairo_clip(cr);
  if (scenario.num_destinations() == 2) {
    DrawHyperbola(canvas, axes, scenario);
  } else if (scenario.num_destinations() > 2) {
    DrawPreferenceRaster(canvas, axes, scenario);
  }
  cairo_restore(cr);
}

std::vector<LegendEntry> PreferenceLegend(const Style& style, const Scenario& scenario,
                                          bool compact) {
  if (scenario.num_destinations() < 2) return {};
  const std::string& n1 = scenario.destinations[0].name;
  const std::string& n2 = scenario.destinations[1].name;
  auto swatch = [&style](Color tint) {
    return [tint, w = style.sample_width, h = style.sample_height](const Canvas& canvas, double x,
                                                                   double y) {
      cairo_rectangle(canvas.cr(), x, y, w, h);
      canvas.SetColor(Color{1, 1, 1});
      cairo_fill_preserve(canvas.cr());
      canvas.SetColor(tint.WithAlpha(tint.a * 1.6));
      cairo_fill(canvas.cr());
    };
  };
  std::string speed_note;
  for (const Robot& robot : scenario.robots) {
    if (robot.speed != scenario.robots.front().speed) {
      speed_note = fmt::format(" at {}'s speed", scenario.robots.front().name);
    }
  }
  // What the tint says: the lone robot's preference with failures ignored (LoneReward).
  auto region = [&](const std::string& name) {
    return compact ? fmt::format("no-failure pref. {}", name)
                   : fmt::format("no-failure preference: {}{} (lone robot, failures ignored)", name,
                                 speed_note);
  };
  if (scenario.num_destinations() > 2 && compact) {
    // One entry for all tints: a swatch striped in the first few.
    const int m = std::min(scenario.num_destinations(), 4);
    return {{[m, w = style.sample_width, h = style.sample_height](const Canvas& canvas, double x,
                                                                  double y) {
               for (int j = 0; j < m; ++j) {
                 cairo_rectangle(canvas.cr(), x + j * w / m, y, w / m, h);
                 canvas.SetColor(Color{1, 1, 1});
                 cairo_fill_preserve(canvas.cr());
                 const Color tint = RegionTint(j);
                 canvas.SetColor(tint.WithAlpha(tint.a * 1.6));
                 cairo_fill(canvas.cr());
               }
             },
             "no-failure pref. (tints)"},
            {[w = style.sample_width](const Canvas& canvas, double x, double y) {
               cairo_set_line_width(canvas.cr(), 2.0);
               canvas.SetColor(kBoundaryColor);
               StrokeLine(canvas, {x, y + 7}, {x + w, y + 7});
             },
             "indifference (eq. 17)"}};
  }
  if (scenario.num_destinations() > 2) {
    std::vector<LegendEntry> legend;
    for (int j = 0; j < scenario.num_destinations(); ++j) {
      legend.push_back({swatch(RegionTint(j)), region(scenario.destinations[j].name)});
    }
    legend.push_back({[w = style.sample_width](const Canvas& canvas, double x, double y) {
                        cairo_set_line_width(canvas.cr(), 2.0);
                        canvas.SetColor(kBoundaryColor);
                        StrokeLine(canvas, {x, y + 7}, {x + w, y + 7});
                      },
                      compact ? "indifference (eq. 17)"
                              : "indifference: equal M(d) − c|d−q|/v (eq. (17) for each pair)"});
    return legend;
  }
  return {
      {swatch(RegionTint(0)), region(n1)},
      {swatch(RegionTint(1)), region(n2)},
      {[w = style.sample_width](const Canvas& canvas, double x, double y) {
         StrokeBoundaryStyle(canvas);
         StrokeLine(canvas, {x, y + 7}, {x + w, y + 7});
       },
       compact ? std::string("indifference (eq. 17)")
               : fmt::format("indifference, eq. (17): |{0}−q| − |{1}−q| = v(M({0}) − M({1}))/c", n2,
                             n1)},
  };
}

}  // namespace hedge::internal

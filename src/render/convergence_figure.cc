// The convergence figure (thesis Figures 6, 8, 10): running averages of simulated policies
// against the number of trials on a log axis, each exact expected reward as a dotted line.
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <tuple>

#include "render/figures.h"
#include "render/layout.h"

namespace hedge::internal {
namespace {

// The axes: x from 1 trial to the longest series, y fitted to the exact values and to the
// averages from trial max(10, N / 1000) on: the first trials swing wildly, and fitting the axis
// to them would flatten everything after.
Axes ConvergenceAxes(const std::vector<ConvergenceSeries>& series, const Rect& area) {
  std::int64_t max_trials = 1;
  double y_lo = std::numeric_limits<double>::infinity();
  double y_hi = -y_lo;
  for (const ConvergenceSeries& one : series) {
    max_trials = std::max(max_trials, one.points.back().first);
  }
  const std::int64_t fit_from = std::max<std::int64_t>(10, max_trials / 1000);
  for (const ConvergenceSeries& one : series) {
    for (const auto& [trials, average] : one.points) {
      if (trials >= fit_from || one.points.back().first < fit_from) {
        y_lo = std::min(y_lo, average);
        y_hi = std::max(y_hi, average);
      }
    }
    if (one.exact) {
      y_lo = std::min(y_lo, *one.exact);
      y_hi = std::max(y_hi, *one.exact);
    }
  }
  NiceRange(&y_lo, &y_hi);
  Axes axes;
  axes.area = area;
  axes.log_x = true;
  axes.x_min = 1;
  axes.x_max = std::max<double>(10, max_trials);
  axes.y_min = y_lo;
  axes.y_max = y_hi;
  return axes;
}

// Series k's colour and line: the running averages are solid (the exact values are dotted, so
// a curve never reads as an exact line) in 12 distinct colours; past 12 the colours repeat with
// a long dash-dot that no exact line has.
struct SeriesLook {
  Color color;
  std::vector<double> dash;  // empty: solid
};
SeriesLook LookOf(std::size_t k) {
  static const std::array<const char*, 12> kColors = {"#0072b2", "#d55e00", "#009e73", "#cc79a7",
                                                      "#7b4fa8", "#c98a00", "#56a0d3", "#8c564b",
                                                      "#d0337a", "#2ca02c", "#555555", "#17becf"};
  std::vector<double> dash;
  if (k >= kColors.size()) dash = {12.0, 3.0, 2.0, 3.0};
  return {HexColor(kColors[k % kColors.size()]), dash};
}
// The exact values' line: thin dots in the series' colour, darkened.
const double kExactDash[] = {1.5, 3.0};

void SetDash(const Canvas& canvas, const std::vector<double>& dash) {
  cairo_set_dash(canvas.cr(), dash.empty() ? nullptr : dash.data(), static_cast<int>(dash.size()),
                 0);
}

// The trials drawn: one vertex per half pixel is all a reader can see, so millions of trials
// stay small files.
std::vector<std::size_t> Thinned(const Axes& axes, const ConvergenceSeries& one) {
  std::vector<std::size_t> kept;
  double last_x = -1e300;
  for (std::size_t p = 0; p < one.points.size(); ++p) {
    const double x = axes.X(static_cast<double>(one.points[p].first));
    if (p + 1 < one.points.size() && x - last_x < 0.5) continue;
    kept.push_back(p);
    last_x = x;
  }
  return kept;
}

// average +- sd / sqrt(n): one standard error of the running average.
void DrawBand(const Canvas& canvas, const Axes& axes, const ConvergenceSeries& one,
              const Color& color) {
  if (!one.standard_deviation || !(*one.standard_deviation > 0)) return;
  const std::vector<std::size_t> kept = Thinned(axes, one);
  cairo_t* cr = canvas.cr();
  cairo_new_path(cr);
  auto edge = [&](std::size_t p, double sign) {
    const auto& [trials, average] = one.points[p];
    const double se = *one.standard_deviation / std::sqrt(static_cast<double>(trials));
    // Far off the axis the band is clipped anyway; keep Cairo's coordinates finite and small.
    const double y = std::clamp(axes.Y(average + sign * se), -1e5, 1e5);
    cairo_line_to(cr, axes.X(static_cast<double>(trials)), y);
  };
  for (std::size_t p : kept) edge(p, 1.0);
  for (auto it = kept.rbegin(); it != kept.rend(); ++it) edge(*it, -1.0);
  cairo_close_path(cr);
  canvas.SetColor(color.WithAlpha(0.14));
  cairo_fill(cr);
}

// The exact value's dotted line and the running average.
void DrawSeries(const Canvas& canvas, const Style& style, const Axes& axes,
                const ConvergenceSeries& one, const SeriesLook& look) {
  cairo_t* cr = canvas.cr();
  if (one.exact) {
    cairo_set_dash(cr, kExactDash, 2, 0);
    cairo_set_line_width(cr, 1.6);
    canvas.SetColor(look.color.Mix(style.ink, 0.3));
    StrokeLine(canvas, {axes.area.x, axes.Y(*one.exact)}, {axes.area.right(), axes.Y(*one.exact)});
  }
  SetDash(canvas, look.dash);
  cairo_set_line_width(cr, 1.4);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  canvas.SetColor(look.color);
  cairo_new_path(cr);
  for (std::size_t p : Thinned(axes, one)) {
    const auto& [trials, average] = one.points[p];
    cairo_line_to(cr, axes.X(static_cast<double>(trials)), axes.Y(average));
  }
  cairo_stroke(cr);
  cairo_set_dash(cr, nullptr, 0, 0);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_MITER);
}

// One entry per series (so that 16 fit): its line, and its exact value's dashes beside it.
// `brevity` 0: the full text; 1: without the number of trials; 2: also merged names cut to the
// first and a count; 3: the name and one value, the exact one when known (small figures with
// many policies, whose full legend left the canvas); 4: the first name alone, whole, and how
// many more policies the curve stands for ("toward:r1=d1 (+1)").
void AddLegendEntry(const Style& style, const ConvergenceSeries& one, const SeriesLook& look,
                    std::vector<LegendEntry>* legend, int brevity = 0) {
  const double w = style.sample_width;
  const Color exact_color = look.color.Mix(style.ink, 0.3);
  const bool has_exact = one.exact.has_value();
  std::string name = one.label;
  std::string first = one.label;
  std::size_t others = 0;
  if (const std::size_t at = name.find(" = "); at != std::string::npos) {
    first = name.substr(0, at);
    for (std::size_t next = at; next != std::string::npos; next = name.find(" = ", next + 3)) {
      ++others;
    }
  }
  if (brevity >= 2 && others > 0) name = fmt::format("{} (+{} same)", first, others);
  std::string label = brevity >= 1 ? fmt::format("{}: {:.4f}", name, one.points.back().second)
                                   : fmt::format("{}: {:.4f} after {} trials", name,
                                                 one.points.back().second, one.points.back().first);
  if (has_exact) label += fmt::format("; exact {:.4f}", *one.exact);
  if (brevity >= 3) {
    label = fmt::format("{} {:.3f}", name, has_exact ? *one.exact : one.points.back().second);
  }
  if (brevity >= 4) {
    // Still too many: the value is the dotted line's on the axis; the name is kept whole.
    label = others > 0 ? fmt::format("{} (+{})", first, others) : first;
  }
  legend->push_back({[look, w, exact_color, has_exact](const Canvas& c, double x, double y) {
                       cairo_set_line_width(c.cr(), 1.8);
                       c.SetColor(look.color);
                       if (!look.dash.empty()) {
                         cairo_set_dash(c.cr(), look.dash.data(),
                                        static_cast<int>(look.dash.size()), 0);
                       }
                       StrokeLine(c, {x, y + 4}, {x + w, y + 4});
                       if (!has_exact) return;
                       cairo_set_dash(c.cr(), kExactDash, 2, 0);
                       cairo_set_line_width(c.cr(), 1.6);
                       c.SetColor(exact_color);
                       StrokeLine(c, {x, y + 11}, {x + w, y + 11});
                     },
                     std::move(label)});
}

int ConvergenceColumns(double canvas_width, double legend_width, int brevity = 0) {
  return legend_width >= 0.5 * canvas_width && (canvas_width >= 640 || brevity >= 2) ? 2 : 1;
}

// Where the plot and the legend go, and the legend's columns.
struct ConvergencePlacement {
  Rect area;
  Rect legend;
  int columns = 1;
  bool dense = false;  // DrawLegend's
};
constexpr double kLegendBeside = 20.0;  // between the plot and a legend beside it

double LongestEntry(const Canvas& canvas, const std::vector<LegendEntry>& legend) {
  double longest = 0.0;
  for (const LegendEntry& entry : legend) {
    longest = std::max(
        longest, canvas.MeasureText(entry.label, 0, 0, kLabelFont, HAlign::kLeft, VAlign::kTop).w);
  }
  return longest;
}

// The shortest entries (brevity 4), each on one line, rows close together: beside the plot in one
// or two columns when they fit its height and leave it a third of the width, else under it in as
// many columns as the width holds.
ConvergencePlacement OneLineEntries(const Canvas& canvas, const Style& style,
                                    const std::vector<LegendEntry>& legend) {
  const Margins& m = style.convergence;
  const double w = canvas.width();
  const double h = canvas.height();
  // DrawLegend's padding (8 on each side of the sample, 28 wide), and a little slack.
  const double column = LongestEntry(canvas, legend) + 2 * 8.0 + 28.0 + 4;
  for (const int columns : {1, 2}) {
    const double side = columns * column + 8.0;
    const double height = LegendHeight(canvas, legend, side, columns, true);
    const Rect area{m.left, m.top, w - m.left - side - kLegendBeside - 12, h - m.top - m.bottom};
    if (m.top + height <= h - 8 && area.w >= w / 3) {
      return {area, {area.right() + kLegendBeside, area.y, side, height}, columns, true};
    }
  }
  const double room = w - m.left - m.right;
  const int columns = std::max(1, static_cast<int>((room - 8.0) / column));
  const double width = std::min(room, columns * column + 8.0);
  const double legend_h = LegendHeight(canvas, legend, width, columns, true);
  const Rect area{m.left, m.top, room, std::max(0.3 * h, h - m.top - m.bottom - legend_h - 8)};
  return {area, {m.left, area.bottom() + m.bottom - 4, width, legend_h}, columns, true};
}

// The plot area and the legend's box: the legend beside the plot on wide figures, under it
// (below the x axis' label) on narrow ones, never over the data.
ConvergencePlacement ConvergenceLayout(const Canvas& canvas, const Style& style,
                                       const std::vector<LegendEntry>& legend, int brevity = 0) {
  if (brevity >= 4) return OneLineEntries(canvas, style, legend);
  const bool brief = brevity >= 2;
  const Margins& m = style.convergence;
  const double w = canvas.width();
  const double h = canvas.height();
  constexpr double kMinPlotHeight = 140.0;
  // Wide figures, and narrow ones once the entries are short ("plan 0.660"): beside the plot
  // (under it, a column figure's legend took 45% of the figure).
  if (w >= 800 || brevity >= 3) {
    // Narrow: as wide as the longest short entry on one line, at most 40% of the width.
    const double side = w >= 800 ? std::clamp(0.3 * w, 220.0, 380.0)
                                 : std::clamp(LongestEntry(canvas, legend) + 3 * 8.0 + 28.0 + 2,
                                              0.25 * w, 0.45 * w);  // DrawLegend's padding, sample
    const Rect area{m.left, m.top, w - m.left - side - kLegendBeside - 12, h - m.top - m.bottom};
    const Rect box{area.right() + kLegendBeside, area.y, side,
                   LegendHeight(canvas, legend, side, 1)};
    if (box.bottom() <= h - 8) return {area, box, 1};
  }
  const double width = w - m.left - m.right;
  const int columns = ConvergenceColumns(w, width, brevity);
  const double legend_h = LegendHeight(canvas, legend, width, columns);
  // (brief legends are for small figures: there a shorter plot is better than a cut legend)
  const double plot_h =
      std::max(brief ? 0.3 * h : kMinPlotHeight, h - m.top - m.bottom - legend_h - 8);
  const Rect area{m.left, m.top, width, plot_h};
  return {area, {m.left, area.bottom() + m.bottom - 4, width, legend_h}, columns};
}
}  // namespace

void CheckSeries(const std::vector<ConvergenceSeries>& series) {
  if (series.empty()) throw std::invalid_argument("RenderConvergence: no series to draw");
  for (const ConvergenceSeries& one : series) {
    if (one.points.empty()) {
      throw std::invalid_argument(
          fmt::format("RenderConvergence: series '{}' has no points", one.label));
    }
    std::int64_t previous = 0;
    for (const auto& [trials, average] : one.points) {
      if (trials <= previous || !std::isfinite(average)) {
        throw std::invalid_argument(fmt::format(
            "RenderConvergence: series '{}': point ({}, {}) must have trials > {} and a finite "
            "average",
            one.label, trials, average, previous));
      }
      previous = trials;
    }
    if (one.exact && !std::isfinite(*one.exact)) {
      throw std::invalid_argument(fmt::format(
          "RenderConvergence: series '{}': exact = {} is not finite", one.label, *one.exact));
    }
  }
}

std::vector<ConvergenceSeries> MergeIdentical(const std::vector<ConvergenceSeries>& series) {
  std::vector<ConvergenceSeries> merged;
  for (const ConvergenceSeries& one : series) {
    const auto same = std::find_if(merged.begin(), merged.end(), [&](const ConvergenceSeries& m) {
      return m.points == one.points && m.exact == one.exact &&
             m.standard_deviation == one.standard_deviation;
    });
    if (same == merged.end()) {
      merged.push_back(one);
    } else {
      same->label += " = " + one.label;
    }
  }
  return merged;
}

void DrawConvergenceFigure(const Canvas& canvas, const std::vector<ConvergenceSeries>& given,
                           const RenderOptions& options, DrawnLegend* legend_drawn) {
  const Style style = FigureStyle(options);
  // Policies that behave identically (the same simulated rewards, the same exact value) would
  // draw on top of each other: one curve, one legend entry naming them all.
  const std::vector<ConvergenceSeries> series = MergeIdentical(given);
  // The full legend when it fits under or beside a plot of useful height, else shorter ones
  // (at column size 11 policies' full legend ran off the canvas).
  std::vector<LegendEntry> legend;
  ConvergencePlacement placement;
  for (int brevity = 0; brevity <= 4; ++brevity) {
    legend.clear();
    for (std::size_t k = 0; k < series.size(); ++k) {
      AddLegendEntry(style, series[k], LookOf(k), &legend, brevity);
    }
    placement = ConvergenceLayout(canvas, style, legend, brevity);
    // On the canvas, in at most a quarter of the figure (issue 21).
    const Rect& box = placement.legend;
    if (box.bottom() <= canvas.height() - 4.0 &&
        box.w * box.h <= 0.25 * canvas.width() * canvas.height()) {
      break;
    }
  }
  const Rect& area = placement.area;
  const Axes axes = ConvergenceAxes(series, area);
  std::vector<double> x_ticks = DecadeTicks(axes.x_min, axes.x_max);
  // Every other decade while they are too close to write ("1000" ran into "10000" on a
  // column figure with the legend beside the plot).
  while (x_ticks.size() > 2 && area.w / static_cast<double>(x_ticks.size() - 1) < 48) {
    std::vector<double> thinned;
    for (std::size_t k = 0; k < x_ticks.size(); k += 2) thinned.push_back(x_ticks[k]);
    x_ticks = std::move(thinned);
  }
  const std::vector<double> y_ticks = NiceTicks(axes.y_min, axes.y_max, 8);
  DrawGrid(canvas, axes, x_ticks, y_ticks);

  cairo_t* cr = canvas.cr();
  cairo_save(cr);
  cairo_rectangle(cr, area.x, area.y, area.w, area.h);
  cairo_clip(cr);
  for (std::size_t k = 0; k < series.size(); ++k) {
    DrawBand(canvas, axes, series[k], LookOf(k).color);
  }
  for (std::size_t k = 0; k < series.size(); ++k) {
    DrawSeries(canvas, style, axes, series[k], LookOf(k));
  }
  cairo_restore(cr);
  // The longest y label that the plot's height holds (a short plot under a long legend).
  std::string y_label = "running average reward";
  for (const char* shorter : {"average reward", "reward"}) {
    if (canvas.MeasureText(y_label, 0, 0, kLabelFont, HAlign::kLeft, VAlign::kTop).w <= area.h) {
      break;
    }
    y_label = shorter;
  }
  DrawFrame(canvas, axes, x_ticks, y_ticks, "number of trials (log scale)", y_label);
  DrawTitle(canvas, style, TitleText(options, "Monte Carlo convergence"),
            "running average of simulated rewards ± one standard error; dotted: exact expected "
            "reward");
  const Rect drawn = DrawLegend(canvas, legend, placement.legend.x, placement.legend.y,
                                placement.legend.w, placement.columns, placement.dense);
  if (legend_drawn != nullptr) {
    legend_drawn->box = drawn;
    legend_drawn->labels.clear();
    for (const LegendEntry& entry : legend) legend_drawn->labels.push_back(entry.label);
  }
}

}  // namespace hedge::internal

// hedge::internal drawing helpers for the figures in src/render/: a Cairo surface that draws into
// memory in any of the three formats, text with alignment, data-to-screen axes, ticks and legends.
#pragma once

#include <cairo.h>

#include <Eigen/Core>
#include <algorithm>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "hedge/render/render.h"

namespace hedge::internal {

struct Color {
  double r = 0.0;
  double g = 0.0;
  double b = 0.0;
  double a = 1.0;

  Color WithAlpha(double alpha) const { return {r, g, b, alpha}; }
  // Linear blend towards `other` (t = 0: this colour, t = 1: other).
  Color Mix(const Color& other, double t) const;
};

// From "#rrggbb".
Color HexColor(std::string_view hex, double alpha = 1.0);
// Distinct, colour-blind-friendly colours for robots 0, 1, ...
Color RobotColor(int robot);
// Perceptually ordered colour map (viridis-like) for t in [0, 1].
Color Colormap(double t);

// A rectangle on the canvas, in pixels, y downwards.
struct Rect {
  double x = 0.0;
  double y = 0.0;
  double w = 0.0;
  double h = 0.0;

  double right() const { return x + w; }
  double bottom() const { return y + h; }
  bool Overlaps(const Rect& other) const {
    return x < other.right() && other.x < right() && y < other.bottom() && other.y < bottom();
  }
  // The smallest rectangle holding both.
  Rect Union(const Rect& other) const {
    const double left = std::min(x, other.x);
    const double top = std::min(y, other.y);
    return {left, top, std::max(right(), other.right()) - left,
            std::max(bottom(), other.bottom()) - top};
  }
};

enum class HAlign { kLeft, kCenter, kRight };
enum class VAlign { kTop, kMiddle, kBaseline, kBottom };

// Fonts (pixels). Chosen so that a 900 px wide figure printed one journal column wide keeps
// its smallest text legible.
constexpr double kTickFont = 12.0;
constexpr double kLabelFont = 13.0;
constexpr double kTitleFont = 17.0;

// A Cairo surface drawing into memory. SVG and PDF stream into a buffer; PNG draws into an
// image surface encoded at Finish(). The background is painted white.
class Canvas {
 public:
  Canvas(ImageFormat format, int width, int height);
  ~Canvas();
  Canvas(const Canvas&) = delete;
  Canvas& operator=(const Canvas&) = delete;

  // A canvas that records without encoding, over an unbounded surface, so that InkExtents
  // shows whatever a figure draws beyond width x height (tests).
  static std::unique_ptr<Canvas> Recording(int width, int height);

  cairo_t* cr() const { return cr_; }
  // The drawing's size in its own units (pixels, or 1 / Scale() of them).
  int width() const { return width_; }
  int height() const { return height_; }

  // From now on one unit is `factor` pixels: width() and height() shrink to match, so a figure
  // laid out in units comes out `factor` times larger (fonts, lines and margins alike).
  void Scale(double factor);
  // Recording canvases: the box, in surface pixels, of everything drawn so far.
  Rect InkExtents() const;

  // Completes the drawing and returns the file's bytes; throws std::runtime_error with Cairo's
  // message if anything failed. The canvas cannot be drawn on afterwards.
  std::string Finish();

  void SetColor(const Color& color) const;
  void SetFont(double size, bool bold = false) const;
  // The box `text` would occupy if drawn with DrawText at (x, y) with the same alignment.
  Rect MeasureText(std::string_view text, double x, double y, double size, HAlign h, VAlign v,
                   bool bold = false) const;
  // Draws `text` (UTF-8) anchored at (x, y); returns its box.
  Rect DrawText(std::string_view text, double x, double y, double size, const Color& color,
                HAlign h = HAlign::kLeft, VAlign v = VAlign::kBaseline, bool bold = false) const;
  // Text rotated 90 degrees counter-clockwise (a y axis label), centred at (x, y).
  void DrawVerticalText(std::string_view text, double x, double y, double size,
                        const Color& color) const;
  // Text on a white, slightly transparent box so it stays readable over lines and shading.
  void DrawLabel(std::string_view text, const Rect& box, double size, const Color& color,
                 const Color& border) const;

 private:
  struct RecordingTag {};
  Canvas(RecordingTag, int width, int height);

  ImageFormat format_;
  bool recording_ = false;
  int width_;
  int height_;
  // The encoded bytes for SVG and PDF (written by Cairo's stream callback). Heap-allocated so
  // its address stays valid for the callback.
  std::unique_ptr<std::string> bytes_;
  cairo_surface_t* surface_ = nullptr;
  cairo_t* cr_ = nullptr;
};

// Data coordinates to pixels: x linear or log10, y linear and upwards.
struct Axes {
  Rect area;
  double x_min = 0.0;
  double x_max = 1.0;
  double y_min = 0.0;
  double y_max = 1.0;
  bool log_x = false;

  double X(double x) const;
  double Y(double y) const;
  Eigen::Vector2d ToScreen(const Eigen::Vector2d& p) const { return {X(p.x()), Y(p.y())}; }
  // Pixels per data unit along x (linear axes).
  double XScale() const { return area.w / (x_max - x_min); }
};

// Axes showing the box [lo, hi] inside `area` with the same scale on both axes, centred.
Axes EqualScaleAxes(const Rect& area, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi);

// Round tick values (1, 2, 2.5 or 5 times a power of ten) covering [lo, hi], about
// `target` of them.
std::vector<double> NiceTicks(double lo, double hi, int target);
// Powers of ten within [lo, hi] (lo > 0).
std::vector<double> DecadeTicks(double lo, double hi);
// [lo, hi] widened to round values with a small margin, never empty.
void NiceRange(double* lo, double* hi);

// Light grid, frame, ticks with their values and the axis labels, drawn around `axes.area`.
// Call before the data (the grid goes under it); DrawFrame after, so the frame is on top.
void DrawGrid(const Canvas& canvas, const Axes& axes, const std::vector<double>& x_ticks,
              const std::vector<double>& y_ticks);
void DrawFrame(const Canvas& canvas, const Axes& axes, const std::vector<double>& x_ticks,
               const std::vector<double>& y_ticks, std::string_view x_label,
               std::string_view y_label);
// Tick text: "0.25", "10", "1e+03" for powers of ten on log axes.
std::string TickText(double value, bool log_axis);

// A straight line from a to b (pixels) in the current colour, width and dash.
void StrokeLine(const Canvas& canvas, const Eigen::Vector2d& a, const Eigen::Vector2d& b);
// A disc of `radius` pixels; outlined when outline_width > 0.
void FillCircle(const Canvas& canvas, const Eigen::Vector2d& c, double radius, const Color& fill,
                const Color& outline, double outline_width);

// A filled triangular arrow head with its tip at `tip`, pointing along `direction` (pixels).
void DrawArrowHead(const Canvas& canvas, const Eigen::Vector2d& tip,
                   const Eigen::Vector2d& direction, double length, const Color& color);

// A legend: each entry draws its sample in a 28 x 14 px box with its top-left at (x, y).
struct LegendEntry {
  std::function<void(const Canvas& canvas, double x, double y)> sample;
  std::string label;
};
// Draws the entries in a framed box with its top-left at (x, y), `width` wide, in `columns`
// columns filled row by row (labels wrap at spaces); returns the box. `dense`: rows 17 apart
// instead of 22 (one-line entries of a crowded small figure).
Rect DrawLegend(const Canvas& canvas, const std::vector<LegendEntry>& entries, double x, double y,
                double width, int columns = 1, bool dense = false);
// The height DrawLegend would use.
double LegendHeight(const Canvas& canvas, const std::vector<LegendEntry>& entries, double width,
                    int columns = 1, bool dense = false);

// Places text boxes so they do not overlap: Place() takes candidate boxes in order of
// preference and returns the first that is free, inside `bounds` and `acceptable` (e.g. not
// nearer another curve than its own); failing that the first free one, then the first moved
// outward up to 48 px, else the least crowded.
class LabelPlacer {
 public:
  void Block(const Rect& box) { taken_.push_back(box); }
  Rect Place(const std::vector<Rect>& candidates, const Rect& bounds,
             const std::function<bool(const Rect&)>& acceptable = {});
  // As Place, but gives up (and blocks nothing) when no candidate is free.
  std::optional<Rect> TryPlace(const std::vector<Rect>& candidates, const Rect& bounds,
                               const std::function<bool(const Rect&)>& acceptable = {});
  // As Place, but gives up (and blocks nothing) rather than return a box that overlaps one
  // already placed or leaves `bounds`: a label left out reads better than two on each other.
  std::optional<Rect> TryPlaceNear(const std::vector<Rect>& candidates, const Rect& bounds,
                                   const std::function<bool(const Rect&)>& acceptable = {});
  // As TryPlaceNear, but only ever returns a box that `acceptable` accepts (a label that would
  // read as another mark's is left out instead).
  // The candidates are moved outward up to `rings` times 6 px.
  std::optional<Rect> TryPlaceStrict(const std::vector<Rect>& candidates, const Rect& bounds,
                                     const std::function<bool(const Rect&)>& acceptable,
                                     int rings = 6);

 private:
  std::vector<Rect> taken_;
};

}  // namespace hedge::internal

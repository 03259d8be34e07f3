#include "render/canvas.h"

#include <cairo-pdf.h>
#include <cairo-svg.h>
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace hedge::internal {
namespace {

// The font every figure uses; DejaVu Sans (Debian's fonts-dejavu-core) has the Greek letters
// the labels need. Fontconfig falls back to another sans font if it is missing.
constexpr const char* kFontFamily = "DejaVu Sans";

cairo_status_t AppendToString(void* closure, const unsigned char* data, unsigned int length) {
  static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}

void ThrowOnError(cairo_status_t status, std::string_view what) {
  if (status != CAIRO_STATUS_SUCCESS) {
    throw std::runtime_error(
        fmt::format("{}: Cairo error: {}", what, cairo_status_to_string(status)));
  }
}

}  // namespace

Color Color::Mix(const Color& other, double t) const {
  return {r + (other.r - r) * t, g + (other.g - g) * t, b + (other.b - b) * t,
          a + (other.a - a) * t};
}

Color HexColor(std::string_view hex, double alpha) {
  auto channel = [&](int i) {
    return std::stoi(std::string(hex.substr(1 + 2 * i, 2)), nullptr, 16) / 255.0;
  };
  return {channel(0), channel(1), channel(2), alpha};
}

Color RobotColor(int robot) {
  // r1 golden and r2 pink as in the thesis' figures, then Okabe-Ito-like hues.
  static const std::array<const char*, 8> kPalette = {"#c98a00", "#d0337a", "#0072b2", "#009e73",
                                                      "#7b4fa8", "#d55e00", "#56a0d3", "#666666"};
  return HexColor(kPalette[static_cast<std::size_t>(robot) % kPalette.size()]);
}

Color Colormap(double t) {
  // Viridis sampled at 0, 0.25, 0.5, 0.75, 1.
  static const std::array<Color, 5> kStops = {HexColor("#440154"), HexColor("#3b528b"),
                                              HexColor("#21918c"), HexColor("#5ec962"),
                                              HexColor("#fde725")};
  t = std::clamp(t, 0.0, 1.0) * (kStops.size() - 1);
  const std::size_t i = std::min<std::size_t>(static_cast<std::size_t>(t), kStops.size() - 2);
  return kStops[i].Mix(kStops[i + 1], t - i);
}

Canvas::Canvas(ImageFormat format, int width, int height)
    : format_(format), width_(width), height_(height), bytes_(std::make_unique<std::string>()) {
  switch (format) {
    case ImageFormat::kSvg:
      surface_ = cairo_svg_surface_create_for_stream(AppendToString, bytes_.get(), width, height);
      cairo_svg_surface_set_document_unit(surface_, CAIRO_SVG_UNIT_PX);
      break;
    case ImageFormat::kPdf:
      surface_ = cairo_pdf_surface_create_for_stream(AppendToString, bytes_.get(), width, height);
      break;
    case ImageFormat::kPng:
      surface_ = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, width, height);
      break;
  }
  ThrowOnError(cairo_surface_status(surface_), "creating the drawing surface");
  cr_ = cairo_create(surface_);
  ThrowOnError(cairo_status(cr_), "creating the drawing context");
  cairo_set_source_rgb(cr_, 1, 1, 1);
  cairo_paint(cr_);
}

Canvas::Canvas(RecordingTag, int width, int height)
    : format_(ImageFormat::kSvg),
      recording_(true),
      width_(width),
      height_(height),
      bytes_(std::make_unique<std::string>()) {
  surface_ = cairo_recording_surface_create(CAIRO_CONTENT_COLOR_ALPHA, nullptr);
  ThrowOnError(cairo_surface_status(surface_), "creating the recording surface");
  cr_ = cairo_create(surface_);
  ThrowOnError(cairo_status(cr_), "creating the drawing context");
}

std::unique_ptr<Canvas> Canvas::Recording(int width, int height) {
  return std::unique_ptr<Canvas>(new Canvas(RecordingTag{}, width, height));
}

void Canvas::Scale(double factor) {
  cairo_scale(cr_, factor, factor);
  width_ = static_cast<int>(std::floor(width_ / factor));
  height_ = static_cast<int>(std::floor(height_ / factor));
}

Rect Canvas::InkExtents() const {
  double x = 0, y = 0, w = 0, h = 0;
  if (recording_) cairo_recording_surface_ink_extents(surface_, &x, &y, &w, &h);
  return {x, y, w, h};
}

Canvas::~Canvas() {
  if (cr_ != nullptr) cairo_destroy(cr_);
  if (surface_ != nullptr) cairo_surface_destroy(surface_);
}

std::string Canvas::Finish() {
  ThrowOnError(cairo_status(cr_), "drawing the figure");
  cairo_destroy(cr_);
  cr_ = nullptr;
  if (recording_) {
    // Nothing to encode.
  } else if (format_ == ImageFormat::kPng) {
    cairo_surface_flush(surface_);
    ThrowOnError(cairo_surface_write_to_png_stream(surface_, AppendToString, bytes_.get()),
                 "encoding the PNG");
  } else {
    // Finishing flushes the document's tail (SVG's closing tag, PDF's cross-reference table).
    cairo_surface_finish(surface_);
  }
  ThrowOnError(cairo_surface_status(surface_), "writing the figure");
  cairo_surface_destroy(surface_);
  surface_ = nullptr;
  return std::move(*bytes_);
}

void Canvas::SetColor(const Color& color) const {
  cairo_set_source_rgba(cr_, color.r, color.g, color.b, color.a);
}

void Canvas::SetFont(double size, bool bold) const {
  cairo_select_font_face(cr_, kFontFamily, CAIRO_FONT_SLANT_NORMAL,
                         bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr_, size);
}

Rect Canvas::MeasureText(std::string_view text, double x, double y, double size, HAlign h, VAlign v,
                         bool bold) const {
  SetFont(size, bold);
  const std::string s(text);
  cairo_text_extents_t extents;
  cairo_text_extents(cr_, s.c_str(), &extents);
  cairo_font_extents_t font;
  cairo_font_extents(cr_, &font);
  // Boxes use the font's ascent and descent, not the glyphs', so that labels of one size line
  // up whatever letters they contain.
  const double w = extents.x_advance;
  const double left = h == HAlign::kLeft ? x : h == HAlign::kCenter ? x - w / 2 : x - w;
  double baseline = y;
  switch (v) {
    case VAlign::kTop:
      baseline = y + font.ascent;
      break;
    case VAlign::kMiddle:
      baseline = y + (font.ascent - font.descent) / 2;
      break;
    case VAlign::kBaseline:
      break;
    case VAlign::kBottom:
      baseline = y - font.descent;
      break;
  }
  return {left, baseline - font.ascent, w, font.ascent + font.descent};
}

Rect Canvas::DrawText(std::string_view text, double x, double y, double size, const Color& color,
                      HAlign h, VAlign v, bool bold) const {
  const Rect box = MeasureText(text, x, y, size, h, v, bold);
  cairo_font_extents_t font;
  cairo_font_extents(cr_, &font);
  SetColor(color);
  cairo_move_to(cr_, box.x, box.y + font.ascent);
  cairo_show_text(cr_, std::string(text).c_str());
  cairo_new_path(cr_);
  return box;
}

void Canvas::DrawVerticalText(std::string_view text, double x, double y, double size,
                              const Color& color) const {
  cairo_save(cr_);
  cairo_translate(cr_, x, y);
  cairo_rotate(cr_, -std::numbers::pi / 2);
  DrawText(text, 0, 0, size, color, HAlign::kCenter, VAlign::kMiddle);
  cairo_restore(cr_);
}

void Canvas::DrawLabel(std::string_view text, const Rect& box, double size, const Color& color,
                       const Color& border) const {
  cairo_rectangle(cr_, box.x, box.y, box.w, box.h);
  SetColor(Color{1, 1, 1, 0.85});
  cairo_fill_preserve(cr_);
  SetColor(border);
  cairo_set_line_width(cr_, 0.8);
  cairo_stroke(cr_);
  DrawText(text, box.x + box.w / 2, box.y + box.h / 2, size, color, HAlign::kCenter,
           VAlign::kMiddle);
}

double Axes::X(double x) const {
  if (log_x) {
    const double lo = std::log10(x_min);
    return area.x + (std::log10(x) - lo) / (std::log10(x_max) - lo) * area.w;
  }
  return area.x + (x - x_min) / (x_max - x_min) * area.w;
}

double Axes::Y(double y) const { return area.bottom() - (y - y_min) / (y_max - y_min) * area.h; }

Axes EqualScaleAxes(const Rect& area, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) {
  const Eigen::Vector2d size = (hi - lo).cwiseMax(1e-9);
  const double scale = std::min(area.w / size.x(), area.h / size.y());
  const Eigen::Vector2d centre = (lo + hi) / 2;
  Axes axes;
  axes.area = area;
  axes.x_min = centre.x() - area.w / scale / 2;
  axes.x_max = centre.x() + area.w / scale / 2;
  axes.y_min = centre.y() - area.h / scale / 2;
  axes.y_max = centre.y() + area.h / scale / 2;
  return axes;
}

std::vector<double> NiceTicks(double lo, double hi, int target) {
  std::vector<double> ticks;
  if (!(hi > lo) || target < 1) return ticks;
  const double raw = (hi - lo) / target;
  const double power = std::pow(10.0, std::floor(std::log10(raw)));
  double step = power;
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0}) {
    step = m * power;
    if (step >= raw) break;
  }
  for (double t = std::ceil(lo / step - 1e-9) * step; t <= hi + step * 1e-9; t += step) {
    // Snap values like 0.30000000000000004 and -0 to what a person would write.
    const double snapped = std::round(t / step) * step;
    ticks.push_back(std::abs(snapped) < step * 1e-9 ? 0.0 : snapped);
  }
  return ticks;
}

std::vector<double> DecadeTicks(double lo, double hi) {
  std::vector<double> ticks;
  for (int e = static_cast<int>(std::ceil(std::log10(lo) - 1e-9));
       e <= static_cast<int>(std::floor(std::log10(hi) + 1e-9)); ++e) {
    ticks.push_back(std::pow(10.0, e));
  }
  return ticks;
}

void NiceRange(double* lo, double* hi) {
  if (!(*hi > *lo)) {
    const double pad = std::max(1.0, std::abs(*lo) * 0.1);
    *lo -= pad;
    *hi += pad;
  }
  const double margin = 0.06 * (*hi - *lo);
  *lo -= margin;
  *hi += margin;
}

std::string TickText(double value, bool log_axis) {
  if (log_axis) {
    const int e = static_cast<int>(std::lround(std::log10(value)));
    return e <= 6 ? fmt::format("{}", static_cast<long long>(std::llround(value)))
                  : fmt::format("1e{}", e);
  }
  // Compact for very large or small values, so tick labels stay narrow.
  const double magnitude = std::abs(value);
  if (magnitude >= 1e5 || (magnitude > 0 && magnitude < 1e-3)) {
    std::string text = fmt::format("{:.3g}", value);
    // "1e+05" -> "1e5", "2.5e-08" -> "2.5e-8".
    const std::size_t e = text.find('e');
    if (e != std::string::npos) {
      std::string mantissa = text.substr(0, e);
      std::string exponent = text.substr(e + 1);
      const bool negative = exponent[0] == '-';
      exponent.erase(0, exponent.find_first_not_of("+-"));
      exponent.erase(0, std::min(exponent.find_first_not_of('0'), exponent.size() - 1));
      text = mantissa + "e" + (negative ? "-" : "") + exponent;
    }
    return text;
  }
  return fmt::format("{:g}", value);
}

void DrawGrid(const Canvas& canvas, const Axes& axes, const std::vector<double>& x_ticks,
              const std::vector<double>& y_ticks) {
  cairo_t* cr = canvas.cr();
  cairo_save(cr);
  cairo_set_line_width(cr, 0.6);
  canvas.SetColor(Color{0.88, 0.88, 0.88});
  for (double t : x_ticks) {
    cairo_move_to(cr, axes.X(t), axes.area.y);
    cairo_line_to(cr, axes.X(t), axes.area.bottom());
  }
  for (double t : y_ticks) {
    cairo_move_to(cr, axes.area.x, axes.Y(t));
    cairo_line_to(cr, axes.area.right(), axes.Y(t));
  }
  cairo_stroke(cr);
  cairo_restore(cr);
}

void DrawFrame(const Canvas& canvas, const Axes& axes, const std::vector<double>& x_ticks,
               const std::vector<double>& y_ticks, std::string_view x_label,
               std::string_view y_label) {
  cairo_t* cr = canvas.cr();
  const Color ink{0.15, 0.15, 0.15};
  cairo_save(cr);
  cairo_set_line_width(cr, 1.0);
  canvas.SetColor(ink);
  cairo_rectangle(cr, axes.area.x, axes.area.y, axes.area.w, axes.area.h);
  for (double t : x_ticks) {
    cairo_move_to(cr, axes.X(t), axes.area.bottom());
    cairo_line_to(cr, axes.X(t), axes.area.bottom() + 5);
  }
  for (double t : y_ticks) {
    cairo_move_to(cr, axes.area.x, axes.Y(t));
    cairo_line_to(cr, axes.area.x - 5, axes.Y(t));
  }
  cairo_stroke(cr);
  double widest = 0;
  for (double t : x_ticks) {
    canvas.DrawText(TickText(t, axes.log_x), axes.X(t), axes.area.bottom() + 8, kTickFont, ink,
                    HAlign::kCenter, VAlign::kTop);
  }
  for (double t : y_ticks) {
    const Rect box = canvas.DrawText(TickText(t, false), axes.area.x - 8, axes.Y(t), kTickFont, ink,
                                     HAlign::kRight, VAlign::kMiddle);
    widest = std::max(widest, box.w);
  }
  if (!x_label.empty()) {
    canvas.DrawText(x_label, axes.area.x + axes.area.w / 2, axes.area.bottom() + 26, kLabelFont,
                    ink, HAlign::kCenter, VAlign::kTop);
  }
  if (!y_label.empty()) {
    canvas.DrawVerticalText(y_label, std::max(axes.area.x - 24 - widest, 10.0),
                            axes.area.y + axes.area.h / 2, kLabelFont, ink);
  }
  cairo_restore(cr);
}

void StrokeLine(const Canvas& canvas, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  cairo_move_to(canvas.cr(), a.x(), a.y());
  cairo_line_to(canvas.cr(), b.x(), b.y());
  cairo_stroke(canvas.cr());
}

void FillCircle(const Canvas& canvas, const Eigen::Vector2d& c, double radius, const Color& fill,
                const Color& outline, double outline_width) {
  cairo_t* cr = canvas.cr();
  cairo_new_sub_path(cr);
  cairo_arc(cr, c.x(), c.y(), radius, 0, 2 * std::numbers::pi);
  canvas.SetColor(fill);
  if (outline_width > 0) {
    cairo_fill_preserve(cr);
    cairo_set_line_width(cr, outline_width);
    canvas.SetColor(outline);
    cairo_stroke(cr);
  } else {
    cairo_fill(cr);
  }
}

void DrawArrowHead(const Canvas& canvas, const Eigen::Vector2d& tip,
                   const Eigen::Vector2d& direction, double length, const Color& color) {
  const double norm = direction.norm();
  if (!(norm > 0)) return;
  const Eigen::Vector2d u = direction / norm;
  const Eigen::Vector2d n(-u.y(), u.x());
  const Eigen::Vector2d base = tip - length * u;
  cairo_t* cr = canvas.cr();
  cairo_move_to(cr, tip.x(), tip.y());
  cairo_line_to(cr, base.x() + 0.4 * length * n.x(), base.y() + 0.4 * length * n.y());
  cairo_line_to(cr, base.x() - 0.4 * length * n.x(), base.y() - 0.4 * length * n.y());
  cairo_close_path(cr);
  canvas.SetColor(color);
  cairo_fill(cr);
}

namespace {

constexpr double kLegendPad = 8.0;
constexpr double kLegendSample = 28.0;
constexpr double kLegendLine = 17.0;
constexpr double kLegendGap = 5.0;
constexpr double kDenseLine = 16.0;  // still room for a sample 14 high
constexpr double kDenseGap = 1.0;

// Each label wrapped at spaces to `text_width`.
std::vector<std::vector<std::string>> WrapLabels(const Canvas& canvas,
                                                 const std::vector<LegendEntry>& entries,
                                                 double text_width) {
  std::vector<std::vector<std::string>> lines(entries.size());
  for (std::size_t i = 0; i < entries.size(); ++i) {
    std::string current;
    std::size_t begin = 0;
    const std::string& label = entries[i].label;
    while (begin <= label.size()) {
      std::size_t end = label.find(' ', begin);
      if (end == std::string::npos) end = label.size();
      const std::string word = label.substr(begin, end - begin);
      const std::string candidate = current.empty() ? word : current + " " + word;
      if (!current.empty() &&
          canvas.MeasureText(candidate, 0, 0, kLabelFont, HAlign::kLeft, VAlign::kTop).w >
              text_width) {
        lines[i].push_back(current);
        current = word;
      } else {
        current = candidate;
      }
      begin = end + 1;
    }
    lines[i].push_back(current);
  }
  return lines;
}

struct LegendLayout {
  double line = kLegendLine;
  std::vector<std::vector<std::string>> lines;
  // Row r holds entries [r * columns, (r + 1) * columns); its height is its tallest entry's.
  std::vector<double> row_heights;
  double height = 0.0;
};

LegendLayout LayOutLegend(const Canvas& canvas, const std::vector<LegendEntry>& entries,
                          double width, int columns, bool dense) {
  LegendLayout layout;
  layout.line = dense ? kDenseLine : kLegendLine;
  const double gap = dense ? kDenseGap : kLegendGap;
  const double column_width = (width - kLegendPad) / columns;
  layout.lines = WrapLabels(canvas, entries, column_width - 2 * kLegendPad - kLegendSample);
  layout.height = kLegendPad;
  for (std::size_t first = 0; first < entries.size(); first += columns) {
    std::size_t tallest = 1;
    for (std::size_t i = first; i < std::min(entries.size(), first + columns); ++i) {
      tallest = std::max(tallest, layout.lines[i].size());
    }
    layout.row_heights.push_back(layout.line * tallest + gap);
    layout.height += layout.row_heights.back();
  }
  layout.height += kLegendPad - gap;
  return layout;
}

}  // namespace

double LegendHeight(const Canvas& canvas, const std::vector<LegendEntry>& entries, double width,
                    int columns, bool dense) {
  return LayOutLegend(canvas, entries, width, columns, dense).height;
}

Rect DrawLegend(const Canvas& canvas, const std::vector<LegendEntry>& entries, double x, double y,
                double width, int columns, bool dense) {
  const LegendLayout layout = LayOutLegend(canvas, entries, width, columns, dense);
  const Rect box{x, y, width, layout.height};
  cairo_t* cr = canvas.cr();
  cairo_rectangle(cr, box.x, box.y, box.w, box.h);
  canvas.SetColor(Color{1, 1, 1, 0.92});
  cairo_fill_preserve(cr);
  canvas.SetColor(Color{0.6, 0.6, 0.6});
  cairo_set_line_width(cr, 0.8);
  cairo_stroke(cr);
  const double column_width = (width - kLegendPad) / columns;
  double top = y + kLegendPad;
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const std::size_t row = i / columns;
    const double left = x + kLegendPad + column_width * static_cast<double>(i % columns);
    cairo_save(cr);
    entries[i].sample(canvas, left, top + (layout.line - 14) / 2);
    cairo_restore(cr);
    const auto& lines = layout.lines[i];
    for (std::size_t l = 0; l < lines.size(); ++l) {
      canvas.DrawText(lines[l], left + kLegendPad + kLegendSample, top + layout.line * (l + 0.5),
                      kLabelFont, Color{0.1, 0.1, 0.1}, HAlign::kLeft, VAlign::kMiddle);
    }
    if (i % columns == static_cast<std::size_t>(columns) - 1 || i + 1 == entries.size()) {
      top += layout.row_heights[row];
    }
  }
  return box;
}

namespace {

// Area of `candidate` covered by `taken`, plus a large penalty when it leaves `bounds`.
double Crowding(const Rect& candidate, const std::vector<Rect>& taken, const Rect& bounds) {
  const bool inside = candidate.x >= bounds.x && candidate.right() <= bounds.right() &&
                      candidate.y >= bounds.y && candidate.bottom() <= bounds.bottom();
  double total = inside ? 0.0 : 1e6;
  for (const Rect& other : taken) {
    const double w = std::min(candidate.right(), other.right()) - std::max(candidate.x, other.x);
    const double h = std::min(candidate.bottom(), other.bottom()) - std::max(candidate.y, other.y);
    if (w > 0 && h > 0) total += w * h;
  }
  return total;
}

}  // namespace

std::optional<Rect> LabelPlacer::TryPlace(const std::vector<Rect>& candidates, const Rect& bounds,
                                          const std::function<bool(const Rect&)>& acceptable) {
  const Rect* free = nullptr;
  for (const Rect& candidate : candidates) {
    if (Crowding(candidate, taken_, bounds) > 0.0) continue;
    if (!acceptable || acceptable(candidate)) {
      free = &candidate;
      break;
    }
    if (free == nullptr) free = &candidate;  // free but ambiguous: the fallback
  }
  if (free == nullptr) return std::nullopt;
  taken_.push_back(*free);
  return *free;
}

std::optional<Rect> LabelPlacer::TryPlaceNear(const std::vector<Rect>& candidates,
                                              const Rect& bounds,
                                              const std::function<bool(const Rect&)>& acceptable) {
  if (std::optional<Rect> free = TryPlace(candidates, bounds, acceptable)) return free;
  if (candidates.empty()) return std::nullopt;
  // Nothing free nearby: the candidates moved outward ring by ring (the first candidate's
  // rings first), so that a label rather sits a little off than on top of another.
  constexpr double kRing = 8.0;
  constexpr int kRings = 6;
  for (const Rect& candidate : candidates) {
    for (int ring = 1; ring <= kRings; ++ring) {
      for (const auto& [dx, dy] :
           {std::pair{0, 1}, {0, -1}, {1, 0}, {-1, 0}, {1, 1}, {-1, 1}, {1, -1}, {-1, -1}}) {
        const Rect moved{candidate.x + dx * ring * kRing, candidate.y + dy * ring * kRing,
                         candidate.w, candidate.h};
        if (Crowding(moved, taken_, bounds) == 0.0) {
          taken_.push_back(moved);
          return moved;
        }
      }
    }
  }
  return std::nullopt;
}

std::optional<Rect> LabelPlacer::TryPlaceStrict(const std::vector<Rect>& candidates,
                                                const Rect& bounds,
                                                const std::function<bool(const Rect&)>& acceptable,
                                                int rings) {
  constexpr double kRing = 6.0;
  const int kRings = rings;
  for (int ring = 0; ring <= kRings; ++ring) {
    for (const Rect& candidate : candidates) {
      for (const auto& [dx, dy] : {std::pair{0, 0},
                                   {0, 1},
                                   {0, -1},
                                   {1, 0},
                                   {-1, 0},
                                   {1, 1},
                                   {-1, 1},
                                   {1, -1},
                                   {-1, -1}}) {
        if ((ring == 0) != (dx == 0 && dy == 0)) continue;
        const Rect moved{candidate.x + dx * ring * kRing, candidate.y + dy * ring * kRing,
                         candidate.w, candidate.h};
        if (Crowding(moved, taken_, bounds) == 0.0 && acceptable(moved)) {
          taken_.push_back(moved);
          return moved;
        }
      }
    }
  }
  return std::nullopt;
}

Rect LabelPlacer::Place(const std::vector<Rect>& candidates, const Rect& bounds,
                        const std::function<bool(const Rect&)>& acceptable) {
  if (std::optional<Rect> free = TryPlaceNear(candidates, bounds, acceptable)) return *free;
  const Rect* best = &candidates.front();
  double least = std::numeric_limits<double>::infinity();
  for (const Rect& candidate : candidates) {
    const double crowding = Crowding(candidate, taken_, bounds);
    if (crowding < least) {
      least = crowding;
      best = &candidate;
    }
  }
  taken_.push_back(*best);
  return *best;
}

}  // namespace hedge::internal

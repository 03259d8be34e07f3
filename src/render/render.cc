// The public entry points of the figures (hedge/render/render.h): formats, options, and the
// atomic write; each figure is drawn by its own file in src/render/.
#include "hedge/render/render.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <stdexcept>

#include "hedge/io/atomic_file.h"
#include "enum_names.h"
#include "render/canvas.h"
#include "render/figures.h"

namespace hedge {
namespace {

using internal::Canvas;

void ThrowUnlessValid(const RenderOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("RenderOptions: " + why);
}

template <typename Draw>
std::string Render(ImageFormat format, const RenderOptions& options, const Draw& draw) {
  ThrowUnlessValid(options);
  Canvas canvas(format, options.width, options.height);
  if (options.font_scale != 1.0) canvas.Scale(options.font_scale);
  draw(canvas);
  return canvas.Finish();
}

}  // namespace

namespace {
constexpr internal::EnumNames<ImageFormat, 3> kImageFormatNames = {{
    {ImageFormat::kSvg, "svg"},
    {ImageFormat::kPng, "png"},
    {ImageFormat::kPdf, "pdf"},
}};
static_assert(internal::IsCompleteTable(kImageFormatNames));
}  // namespace

std::string_view ToString(ImageFormat format) {
  return internal::NameOf(kImageFormatNames, format);
}

ImageFormat ParseImageFormat(std::string_view text) {
  return internal::ParseName(kImageFormatNames, "image format", text);
}

ImageFormat ImageFormatFromPath(const std::string& path) {
  std::string extension = std::filesystem::path(path).extension().string();
  if (extension.empty()) {
    throw std::invalid_argument(
        fmt::format("'{}' has no extension: name the image .svg, .png or .pdf", path));
  }
  std::string lower = extension.substr(1);
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  for (ImageFormat format : {ImageFormat::kSvg, ImageFormat::kPng, ImageFormat::kPdf}) {
    if (lower == ToString(format)) return format;
  }
  throw std::invalid_argument(fmt::format(
      "unknown image extension '{}' in '{}' (want .svg, .png or .pdf)", extension, path));
}

bool RenderOptions::IsValid(std::string* why) const {
  auto fail = [&](std::string message) {
    if (why != nullptr) *why = std::move(message);
    return false;
  };
  // The layout needs 480 x 360 units; a unit is font_scale pixels (points).
  if (!(font_scale >= 0.1 && font_scale <= 10)) {
    return fail(fmt::format("font_scale = {} must be in [0.1, 10]", font_scale));
  }
  if (width < 480 * font_scale || width > 20000) {
    return fail(fmt::format("width = {} must be in [{}, 20000] pixels (480 x font_scale {})", width,
                            480 * font_scale, font_scale));
  }
  if (height < 360 * font_scale || height > 20000) {
    return fail(fmt::format("height = {} must be in [{}, 20000] pixels (360 x font_scale {})",
                            height, 360 * font_scale, font_scale));
  }
  if (!(min_probability >= 0 && min_probability <= 1)) {
    return fail(fmt::format("min_probability = {} must be in [0, 1]", min_probability));
  }
  if (label_every < 0) {
    return fail(fmt::format("label_every = {} must be >= 0 (0: automatic)", label_every));
  }
  if (max_route_labels < 0) {
    return fail(fmt::format("max_route_labels = {} must be >= 0", max_route_labels));
  }
  if (!(min_route_probability >= 0 && min_route_probability <= 1)) {
    return fail(fmt::format("min_route_probability = {} must be in [0, 1]", min_route_probability));
  }
  return true;
}

std::string RenderPlanToString(const Plan& plan, const RenderOptions& options, ImageFormat format) {
  return Render(format, options,
                [&](const Canvas& canvas) { internal::DrawPlanFigure(canvas, plan, options); });
}

void RenderPlan(const Plan& plan, const RenderOptions& options, const std::string& path) {
  const ImageFormat format = ImageFormatFromPath(path);
  WriteFileAtomically(path, RenderPlanToString(plan, options, format));
}

std::string RenderConvergenceToString(const std::vector<ConvergenceSeries>& series,
                                      const RenderOptions& options, ImageFormat format) {
  internal::CheckSeries(series);
  return Render(format, options, [&](const Canvas& canvas) {
    internal::DrawConvergenceFigure(canvas, series, options);
  });
}

void RenderConvergence(const std::vector<ConvergenceSeries>& series, const RenderOptions& options,
                       const std::string& path) {
  const ImageFormat format = ImageFormatFromPath(path);
  WriteFileAtomically(path, RenderConvergenceToString(series, options, format));
}

std::string RenderSweepToString(const SweepResult& sweep, const RenderOptions& options,
                                ImageFormat format) {
  if (sweep.points.size() < 2 || sweep.watched < 0 ||
      sweep.watched >= sweep.scenario.num_robots() || sweep.target < 0) {
    throw std::invalid_argument(fmt::format(
        "RenderSweep: need at least 2 points and a watched robot (got {} points, watched {})",
        sweep.points.size(), sweep.watched));
  }
  return Render(format, options,
                [&](const Canvas& canvas) { internal::DrawSweepFigure(canvas, sweep, options); });
}

void RenderSweep(const SweepResult& sweep, const RenderOptions& options, const std::string& path) {
  const ImageFormat format = ImageFormatFromPath(path);
  WriteFileAtomically(path, RenderSweepToString(sweep, options, format));
}

}  // namespace hedge

// Figures of the checkpoint-schedule search (hedge::ScheduleOptimizer), drawn with the same
// Cairo code as the plan figures: SVG, PNG or PDF.
#pragma once

#include <string>
#include <string_view>

#include "hedge/render/render.h"
#include "hedge/schedule.h"

namespace hedge {

enum class ScheduleFigure {
  kValueByCount,  // E*_K against K: optimal and evenly spaced, the net curve when a cost is set
  kLandscape,     // K = 2: E*(tau_1) over (0, H) with the optimum marked
  kHeatMap,       // K = 3: E*(tau_1, tau_2) as a heat map with the optimum marked
};
std::string_view ToString(ScheduleFigure figure);
// Inverse of ToString ("value_by_count", "landscape", "heat_map"); throws std::invalid_argument.
ScheduleFigure ParseScheduleFigure(std::string_view text);

// Throws std::invalid_argument when the result lacks what the figure needs (no per-count
// rows, no landscape, no heat map) or the options are invalid. Without options.title the title
// is the figure's own, after `scenario_name` when one is given.
std::string RenderScheduleToString(const ScheduleOptimizer::Result& result, ScheduleFigure figure,
                                   const RenderOptions& options, ImageFormat format,
                                   const std::string& scenario_name = "");
// As above, written atomically to `path` in the format of its extension.
void RenderSchedule(const ScheduleOptimizer::Result& result, ScheduleFigure figure,
                    const RenderOptions& options, const std::string& path,
                    const std::string& scenario_name = "");

}  // namespace hedge

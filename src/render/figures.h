// hedge::internal: the figures render.cc dispatches to, one source file each.
#pragma once

#include <vector>

#include "hedge/render/render.h"
#include "render/canvas.h"

namespace hedge::internal {

void DrawPlanFigure(const Canvas& canvas, const Plan& plan, const RenderOptions& options);
void DrawSweepFigure(const Canvas& canvas, const SweepResult& sweep, const RenderOptions& options);
// Throws std::invalid_argument for no series, or an empty or disordered one.
void CheckSeries(const std::vector<ConvergenceSeries>& series);
void DrawConvergenceFigure(const Canvas& canvas, const std::vector<ConvergenceSeries>& series,
                           const RenderOptions& options);

}  // namespace hedge::internal

// hedge::internal: the plane shaded by the destination a lone robot prefers
// (analysis/preference_region.h), for the plan and sweep figures.
#pragma once

#include <vector>

#include "render/canvas.h"
#include "render/layout.h"

namespace hedge::internal {

// The tint of destination j's region.
Color RegionTint(int destination);

// Shades axes.area by the preferred destination of a lone robot at the first robot's speed:
// with two destinations the exact eq. (17) hyperbola and its dashed boundary.
void DrawPreferenceShading(const Canvas& canvas, const Style& style, const Axes& axes,
                           const Scenario& scenario);
// The legend entries that explain the shading.
// The regions are thesis eq. (17) without failures (analysis/preference_region.h LoneReward):
// named "no-failure preference", since with failure rates the plan's lone survivor, which
// weighs each destination by its chance to report, may choose otherwise. `compact`: short
// labels for small figures.
std::vector<LegendEntry> PreferenceLegend(const Style& style, const Scenario& scenario,
                                          bool compact = false);

}  // namespace hedge::internal

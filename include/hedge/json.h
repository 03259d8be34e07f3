// JSON output of plans (README "JSON output"), for other programs to read.
#pragma once

#include <nlohmann/json.hpp>

#include "hedge/planner.h"

namespace hedge {

// {"scenario", "expected_reward", "nodes": [...], "outcomes": [...], "summary": {...}}: every
// node with its knowledge state, positions and (decision nodes) waypoints, every outcome with
// who goes where, and the planner's summary.
nlohmann::json ToJson(const Plan& plan);

}  // namespace hedge

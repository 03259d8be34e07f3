// JSON output of plans (README "JSON output"), for other programs to read.
#pragma once

#include <ostream>

#include <nlohmann/json.hpp>

#include "hedge/planner.h"

namespace hedge {

// {"scenario", "expected_reward", "nodes": [...], "outcomes": [...], "finishes": [...],
// "summary": {...}}: every
// node with its knowledge state, positions and (decision nodes) waypoints, every outcome with
// who goes where, and the planner's summary.
nlohmann::json ToJson(const Plan& plan);

// The same document written to `out` as it is built, one node or outcome per line: for large
// plans (k = 1024 has 4,097 nodes) it needs a fraction of ToJson's memory and time.
void WriteJson(const Plan& plan, std::ostream& out);

}  // namespace hedge

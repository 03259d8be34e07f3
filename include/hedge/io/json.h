// JSON plans (docs/file-formats.md, "JSON output"): written for other programs to read, and read
// back so that a saved plan can be simulated or drawn without planning again.
#pragma once

#include <ostream>
#include <stdexcept>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "hedge/planner.h"

namespace hedge {

// {"bound" (when the plan has one), "expected_reward", "finishes", "input", "nodes", "outcomes",
// "scenario", "summary"}: the scenario planned for (`input`, in the scenario file's schema), every
// node with its knowledge state, positions and (decision nodes) waypoints, every outcome with who
// goes where, and the planner's summary.
nlohmann::json ToJson(const Plan& plan);

// {"value", "method", "confidence" (null when exact), "standard_error", "samples", "patterns",
// "no_failure_value"}: a plan's "bound" member.
nlohmann::json BoundJson(const Bound& bound);

// The same document written to `out` as it is built, one node or outcome per line: for large
// plans (k = 1024 has 4,097 nodes) it needs a fraction of ToJson's memory and time.
void WriteJson(const Plan& plan, std::ostream& out);

// A plan document that cannot be used: malformed (the message names the JSON path and the
// value, "nodes[3].waypoints.r1 = \"x\": must be a list of 2 numbers"), not the tree of its
// input, or with an expected reward that its input and waypoints do not give.
class PlanFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Rebuilds the plan of a ToJson/WriteJson document without planning: the scenario from
// "input", the belief tree from it and the nodes' finish orders, the policy from the
// waypoints, the summary from "summary"; then recomputes the exact expected reward with
// hedge::Evaluate. Throws PlanFileError when the document is malformed or the recomputed value
// differs from the file's by more than tolerance * max(1, |recomputed|): "expected_reward in
// file = X, recomputed = Y". What the file derives from its input and waypoints (nodes' time,
// probability, positions and closed, the outcomes and finishes) may be left out but, when
// there, must agree to the same tolerance: "outcomes[2].contribution = X: the input's plan has
// Y there". Only the summary's counts and timings are taken as written.
Plan ReadPlanJson(const nlohmann::json& document, double tolerance = 1e-9);

// ReadPlanJson of the JSON text `text`: PlanFileError "not JSON: ..." when it does not parse
// (a number beyond a double's range, "1e400", included).
Plan ReadPlanJsonText(std::string_view text, double tolerance = 1e-9);

// ReadPlanJsonText of the file at `path`; every message starts with the path.
Plan ReadPlanJsonFile(const std::string& path, double tolerance = 1e-9);

}  // namespace hedge

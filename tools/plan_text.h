// The plan as `hedge plan` prints it (tools/plan_command.cc), for the subcommands that show a
// plan too (schedule).
#pragma once

#include <string>

#include "hedge/planner.h"

namespace hedge::cli {

// Expected reward, decision nodes with their moves, finishes, outcomes, the chance that each
// robot completes each destination, and the brief summary; nodes and outcomes less likely than
// `min_probability` are left out (and counted).
void PrintPlan(const Plan& plan, double min_probability = 0.0);

// "Upper bound on any policy: B (method[, 95% confidence]); gap G (P% of the bound)" for a
// policy worth `value`.
std::string BoundLine(const Bound& bound, double value);

}  // namespace hedge::cli

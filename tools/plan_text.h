// The plan as `hedge plan` prints it (tools/plan_command.cc), for the subcommands that show a
// plan too (schedule).
#pragma once

#include <string>

#include <Eigen/Core>

#include "hedge/planner.h"

namespace hedge::cli {

// Expected reward, decision nodes with their moves, finishes, outcomes, the chance that each
// robot completes each destination, and the brief summary; nodes and outcomes less likely than
// `min_probability` are left out (and counted).
// A planned position as the scenario writes it: "(x, y)", or "(lat, lon)" in a geodetic frame.
std::string PositionText(const Scenario& scenario, const Eigen::Vector2d& planned);

void PrintPlan(const Plan& plan, double min_probability = 0.0);

}  // namespace hedge::cli

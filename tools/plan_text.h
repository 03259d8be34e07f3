// The plan as `hedge plan` prints it (tools/plan_command.cc), for the subcommands that show a
// plan too (schedule).
#pragma once

#include "hedge/planner.h"

namespace hedge::cli {

// Expected reward, decision nodes with their moves, finishes, outcomes and the brief summary.
void PrintPlan(const Plan& plan);

}  // namespace hedge::cli

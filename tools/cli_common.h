// Shared by the hedge subcommands: exit statuses, error reporting, option helpers, progress.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "hedge/belief_tree.h"
#include "hedge/io/atomic_file.h"
#include "hedge/io/json.h"
#include "hedge/io/scenario_file.h"
#include "hedge/scenario.h"

namespace hedge::cli {

// Exit statuses (docs/cli.md).
constexpr int kExitOk = 0;
constexpr int kExitInvalidScenario = 1;
constexpr int kExitUsage = 2;

// A subcommand registers itself on the app and returns what to run once parsing succeeded.
using Command = std::function<int()>;

// Runs `body`, turning hedge's exceptions into messages on stderr (one line per problem,
// prefixed "error: FILE: ") and exit status 1. `file` names the input in messages ("-" is
// shown as <stdin>).
int Guarded(const std::string& file, const std::function<int()>& body);

// For commands that take a scenario FILE or --plan PLAN.json: says that exactly one is needed
// and returns kExitUsage.
int MissingScenario(std::string_view command);

// Space-separated names of the robots in `set`, or "-".
std::string RobotNames(const Scenario& scenario, RobotSet set);

// Prints `json` on stdout, indented by 2, streamed (a plan's JSON runs to megabytes: building
// one string first would double the memory and time).
void PrintJson(const nlohmann::json& json);

// Flushes std::cout and throws std::runtime_error if writing to it failed (a full disk, a
// closed pipe), so that the command exits 1 instead of reporting success.
void FlushStandardOutput();

// Output files are written atomically (hedge/io/atomic_file.h).
using hedge::WriteFileAtomically;

// For count options (trials, starts, node limits): lets "1e6" or "2.0" through as the integer
// they are; text that is not a whole number is refused by the option's own conversion.
CLI::Validator WholeNumber();

// Each subcommand lives in its own file (tools/*_command.cc).
Command AddPlanCommand(CLI::App& app);
Command AddSimulateCommand(CLI::App& app);  // tools/simulate_command.cc
Command AddCompareCommand(CLI::App& app);   // tools/compare_command.cc
Command AddRenderCommand(CLI::App& app);    // tools/render_command.cc
Command AddSweepCommand(CLI::App& app);     // tools/sweep_command.cc
Command AddScheduleCommand(CLI::App& app);  // tools/schedule_command.cc
Command AddViewCommand(CLI::App& app);      // tools/view_command.cc
Command AddExportCommand(CLI::App& app);    // tools/export_command.cc
Command AddNextCommand(CLI::App& app);      // tools/next_command.cc

}  // namespace hedge::cli

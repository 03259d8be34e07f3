// Shared by the hedge subcommands: exit statuses, error reporting, option helpers, progress.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <string_view>
#include <thread>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "hedge/belief_tree.h"
#include "hedge/io/atomic_file.h"
#include "hedge/io/json.h"
#include "hedge/io/scenario_file.h"
#include "hedge/scenario.h"

namespace hedge::cli {

// Exit statuses (README "Command line").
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

// A progress bar on stderr, only when stderr is a terminal and only once the run has taken a
// second: short runs and pipes see nothing.
class ProgressBar {
 public:
  // `unit` names what Callback counts ("trials").
  explicit ProgressBar(std::string label, std::string unit = "trials");
  ~ProgressBar();
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  // For computations that report (done, total); empty when stderr is not a terminal.
  std::function<bool(std::int64_t, std::int64_t)> Callback();
  // Draws `fraction` filled with `detail` after it, once a second has passed.
  void Draw(double fraction, std::string_view detail);
  bool enabled() const { return enabled_; }
  double ElapsedSeconds() const;

 private:
  std::string label_;
  std::string unit_;
  bool enabled_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point start_;
};

// While it lives, a ProgressBar redrawn from a thread of its own, for a computation that does
// not report progress: it fills with the elapsed time over `budget_seconds` (the time limit;
// 0 = no limit, then it shows the elapsed time only).
class ElapsedProgress {
 public:
  ElapsedProgress(std::string label, double budget_seconds);
  ~ElapsedProgress();
  ElapsedProgress(const ElapsedProgress&) = delete;
  ElapsedProgress& operator=(const ElapsedProgress&) = delete;

 private:
  ProgressBar bar_;
  double budget_seconds_;
  std::mutex mutex_;
  std::condition_variable stop_;
  bool stopping_ = false;
  std::thread thread_;
};

// Each subcommand lives in its own file (tools/*_command.cc).
Command AddPlanCommand(CLI::App& app);
Command AddSimulateCommand(CLI::App& app);  // tools/simulate_command.cc
Command AddCompareCommand(CLI::App& app);   // tools/simulate_command.cc
Command AddRenderCommand(CLI::App& app);  // tools/render_command.cc
Command AddSweepCommand(CLI::App& app);   // tools/render_command.cc

}  // namespace hedge::cli

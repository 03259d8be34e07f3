// Shared by hedge simulate and hedge compare: policies by their CLI name, scoring a policy
// exactly and by simulation, the convergence plot, and the common options.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_common.h"
#include "figure_arguments.h"
#include "hedge/baselines.h"
#include "hedge/mission.h"
#include "hedge/planner.h"
#include "hedge/simulate.h"

namespace hedge::cli {

// A policy with its tree, by its CLI name.
struct NamedPolicy {
  std::string name;
  PolicyTree policy_tree;
};

// "plan" or a baseline (ParseBaseline's syntax); a deprecated spelling is noted on stderr.
// `plan`, when given, is the plan already made (reused for "plan", a start for toward); else
// "plan" is planned exactly within `planner`'s limits (PlanExactly), as a toward baseline is.
NamedPolicy MakePolicy(const Scenario& scenario, const std::string& text,
                       const Planner::Options& planner, const Plan* plan = nullptr);

struct SimulationArguments {
  std::string file;
  std::string plan_file;  // --plan: a saved `hedge plan --json`, used instead of planning
  // --max-seconds and --max-starts: the plan's and each toward baseline's (AddPlanningOptions).
  Planner::Options planner;
  std::string policy = "plan";
  Simulator::Options options;
  bool json = false;
  std::string running_average;
  std::string plot;
  FigureArguments figure;  // --plot's size and title
  // simulate only: --trace FILE.jsonl, --method, and (approximate) the paired comparison.
  std::string trace;
  std::string method = "auto";
  bool compare = true;
  // --failure-times: replay these trials (times[trial][robot]) instead of sampling.
  std::string failure_times_file;
  std::vector<std::vector<double>> failure_times;
  // compare only: the policies to compare (default: the plan and StandardBaselines).
  std::vector<std::string> policies;
};

// One policy simulated and scored exactly. z is NaN ("undefined") without a standard error.
struct Scored {
  std::string name;
  double exact = 0.0;
  SimulationSummary summary;
  double z = 0.0;
};
// With failure_times (times[trial][robot]) the trials are those, replayed, not sampled.
Scored Score(const Scenario& scenario, const NamedPolicy& named, const Simulator::Options& base,
             const std::vector<std::vector<double>>& failure_times = {});

// The thesis' Figures 6, 8, 10: each policy's running average against the trials, with its
// exact expected reward as a line.
// With the scenario's name in the title and each policy's standard error band.
void Plot(const std::string& path, const Scenario& scenario, const std::vector<const Scored*>& rows,
          const FigureArguments& figure);

// Running averages are needed for a plot or a CSV; a bad plot path fails before simulating.
Simulator::Options WithRunningAverage(const SimulationArguments& args);

// JSON has no infinity or NaN: null says "undefined" to readers.
nlohmann::json Number(double value);
// "undefined" for NaN, else the value with `decimals` decimals.
std::string Text(double value, int decimals);

void AddSimulationOptions(CLI::App* command, SimulationArguments& args);

// --- The approximate method's wiring: the one place that uses branch approx's API. ---------
// Which simulator `hedge simulate` runs: the tree Simulator (exact: a plan or a baseline on
// the belief tree) or the OnlineSimulator (approximate: decided at every checkpoint), and why
// (for stderr and the JSON). A saved --plan is always simulated exactly.
struct SimulationMethod {
  bool approximate = false;
  std::string reason;
};
SimulationMethod ChooseSimulationMethod(const Scenario& scenario, const SimulationArguments& args,
                                        bool have_plan);
// The approximate method's policy for `scenario`.
std::unique_ptr<MissionPolicy> MakeApproximatePolicy(const Scenario& scenario);
// The upper bound on any checkpoint policy's expected reward (Ctrl-C stops it early: still a
// bound, looser).
struct BoundReport {
  double value = 0.0;
  std::string method;
  std::optional<double> confidence;
};
BoundReport ComputeBound(const Scenario& scenario);

}  // namespace hedge::cli

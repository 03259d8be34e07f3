// What the fuzz targets share (docs/robustness.md): failing with the
// input, a planner budget small enough for thousands of inputs, and the checks every accepted
// plan must pass whichever reader made it.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>
#include <vector>

#include "hedge/evaluate.h"
#include "hedge/planner.h"
#include "hedge/policy.h"
#include "hedge/render/render.h"
#include "hedge/scenario.h"
#include "hedge/simulate.h"

namespace hedge::fuzz {

// A violation aborts: libFuzzer (and the replay main) report it with the input.
[[noreturn]] inline void Fail(const std::string& what) {
  std::fprintf(stderr, "fuzz target: %s\n", what.c_str());
  std::abort();
}

inline void Require(bool ok, const std::string& what) {
  if (!ok) Fail(what);
}

// A refusal is one non-empty line: the CLI prints it after "error: ".
inline void RequireOneLine(std::string_view message, std::string_view what) {
  Require(!message.empty() && message.find('\n') == std::string_view::npos,
          std::string(what) + " is empty or spans several lines: " + std::string(message));
}

// Scenarios the deep targets plan, simulate and draw: n, m, k at most this, so that each input
// takes milliseconds and the fuzzer spends its time on inputs.
constexpr int kMaxDeepSize = 3;

inline bool SmallEnough(const Scenario& s) {
  return s.num_robots() <= kMaxDeepSize && s.num_destinations() <= kMaxDeepSize &&
         s.num_checkpoints() <= kMaxDeepSize;
}

// Options that may come and go as the planner grows: reduced when this build has them.
template <typename Options>
void ReduceOptionalSearches(Options& options) {
  if constexpr (requires { options.max_subtree_passes; }) options.max_subtree_passes = 0;
}

inline Planner::Options SmallBudget() {
  Planner::Options options;
  options.max_enumerated_choices = 16;
  options.max_starts = 2;
  options.max_alternations = 3;
  options.max_finish_passes = 1;
  options.max_lbfgs_iterations = 30;
  // One thread: libFuzzer runs one input at a time, and threads only add start-up cost.
  options.num_threads = 1;
  ReduceOptionalSearches(options);
  return options;
}

// No plan can earn more than the sum of the min(n, m) largest positive rewards.
inline double ObviousBound(const Scenario& s) {
  std::vector<double> rewards;
  for (const Destination& d : s.destinations) rewards.push_back(std::max(0.0, d.reward));
  std::sort(rewards.rbegin(), rewards.rend());
  rewards.resize(std::min<std::size_t>(rewards.size(), s.robots.size()));
  double total = 0.0;
  for (double r : rewards) total += r;
  return total;
}

// Largest coordinate magnitude: waypoints are rounded to its ulp, so reachability is checked
// to a tolerance relative to it.
inline double Scale(const Scenario& s, const Policy& policy) {
  double scale = 1.0;
  for (const Robot& r : s.robots) scale = std::max(scale, r.start.cwiseAbs().maxCoeff());
  for (const Destination& d : s.destinations) {
    scale = std::max(scale, d.position.cwiseAbs().maxCoeff());
  }
  for (const auto& w : policy.waypoints) scale = std::max(scale, w.cwiseAbs().maxCoeff());
  return scale;
}

// Everything a plan's consumers rely on: drivable, a finite exact value below the obvious
// bound that a fresh evaluation repeats, outcomes that add up to it, a simulation that runs,
// and a figure that draws.
inline void CheckPlan(const Plan& plan) {
  const Scenario& scenario = plan.scenario;
  const double value = plan.evaluation.expected_reward;
  Require(std::isfinite(value), "expected reward is not finite");
  const double bound = ObviousBound(scenario);
  Require(value <= bound + 1e-9 * std::max(1.0, std::abs(bound)),
          "expected reward " + std::to_string(value) + " above the upper bound " +
              std::to_string(bound));
  std::string unreachable;
  Require(IsDrivable(scenario, plan.tree, plan.policy, &unreachable,
                     1e-9 * Scale(scenario, plan.policy)),
          unreachable);
  const Evaluation again = Evaluate(scenario, plan.tree, plan.policy);
  Require(std::abs(again.expected_reward - value) <= 1e-9 * std::max(1.0, std::abs(value)),
          "re-evaluating the plan gives a different expected reward");
  double total = 0.0;
  for (const auto* list : {&again.outcomes, &again.finishes}) {
    for (const Outcome& outcome : *list) {
      Require(outcome.probability >= 0.0 && outcome.probability <= 1.0,
              "outcome probability outside [0, 1]");
      Require(std::isfinite(outcome.contribution), "outcome contribution is not finite");
      total += outcome.contribution;
      for (const Route& route : outcome.routes) {
        Require(std::isfinite(route.arrival) && std::isfinite(route.reward),
                "route arrival or reward is not finite");
        Require(route.completion_probability >= 0.0 && route.completion_probability <= 1.0,
                "completion probability outside [0, 1]");
      }
    }
  }
  Require(std::abs(total - value) <= 1e-9 * std::max(1.0, std::abs(total)),
          "outcome contributions do not add up to the expected reward");

  // A few trials: the simulator compiles the whole plan before the first one, and each
  // trial's reward is bounded by the best min(n, m) rewards like the expectation.
  Simulator::Options simulation;
  simulation.trials = 16;
  simulation.num_threads = 1;
  simulation.running_average_points = 4;
  const SimulationSummary summary = Simulate(scenario, plan.tree, plan.policy, simulation);
  Require(summary.trials == simulation.trials, "the simulation ran fewer trials than asked");
  Require(
      std::isfinite(summary.mean) && summary.mean <= bound + 1e-9 * std::max(1.0, std::abs(bound)),
      "simulated mean " + std::to_string(summary.mean) + " not finite or above the bound");

  // Drawn to memory: SVG is the cheapest format and exercises the same layout code.
  RenderOptions render;
  render.width = 480;
  render.height = 360;
  const std::string svg = RenderPlanToString(plan, render, ImageFormat::kSvg);
  Require(svg.find("<svg") != std::string::npos, "the figure is not an SVG");
}

}  // namespace hedge::fuzz

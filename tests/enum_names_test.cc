// Every public enum's names, as the files, the CLI and the docs spell them: ToString gives each
// enumerator its name, the parser (where there is one) takes it back, and an unknown name is
// refused with the list of the known ones. Each table below is written from the docs, not
// from src/, so a name missing from a library table (ToString would say "unknown") or a
// renamed one fails here.
#include <functional>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include <doctest/doctest.h>

#include "hedge/baselines.h"
#include "hedge/belief_tree.h"
#include "hedge/mission.h"
#include "hedge/planner.h"
#include "hedge/render/render.h"
#include "hedge/render/schedule_figure.h"
#include "hedge/schedule.h"
#include "hedge/simulate.h"
#include "hedge/stop_condition.h"
#include "hedge/sweep.h"

namespace {

template <typename Enum>
struct Names {
  std::string_view what;  // as the parser's message names the kind of name
  std::vector<std::pair<Enum, std::string_view>> names;
  // Empty for the enums that are only printed.
  std::function<Enum(std::string_view)> parse;
  std::string_view expected;  // the list the parser's message gives
};

template <typename Enum>
void Check(const Names<Enum>& table) {
  CAPTURE(table.what);
  for (const auto& [value, name] : table.names) {
    CAPTURE(name);
    CHECK(hedge::ToString(value) == name);
    if (table.parse) CHECK(table.parse(name) == value);
  }
  // The enumerator after the last one listed has no name: the list above is the whole table.
  CHECK(hedge::ToString(static_cast<Enum>(table.names.size())) == "unknown");
  if (!table.parse) return;
  const std::string message = "unknown " + std::string(table.what) + " 'nonsense' (expected " +
                              std::string(table.expected) + ")";
  CHECK_THROWS_WITH_AS(table.parse("nonsense"), message.c_str(), std::invalid_argument);
  // Names are exact: no prefix, no case folding, no surrounding space.
  const std::string_view first = table.names.front().second;
  CHECK_THROWS_AS(table.parse(first.substr(0, first.size() - 1)), std::invalid_argument);
  CHECK_THROWS_AS(table.parse(" " + std::string(first)), std::invalid_argument);
  CHECK_THROWS_AS(table.parse(""), std::invalid_argument);
}

}  // namespace

TEST_CASE("Enum names: every enumerator has its documented name, and the parsers invert ToString") {
  using hedge::BaselineKind, hedge::NodeKind, hedge::PlanTermination, hedge::ScheduleTermination,
      hedge::SimulationTermination, hedge::SweepParameter, hedge::ImageFormat,
      hedge::ScheduleFigure;
  using Reason = hedge::StopCondition::Reason;

  Check<BaselineKind>({"baseline kind",
                       {{BaselineKind::kReactive, "reactive"},
                        {BaselineKind::kFixed, "fixed"},
                        {BaselineKind::kToward, "toward"},
                        {BaselineKind::kCommitted, "committed"}},
                       hedge::ParseBaselineKind,
                       "reactive, fixed, toward or committed"});
  Check<hedge::OrderKind>({"order kind",
                           {{hedge::OrderKind::kWaypoint, "waypoint"},
                            {hedge::OrderKind::kFinish, "finish"},
                            {hedge::OrderKind::kDestination, "destination"},
                            {hedge::OrderKind::kIdle, "idle"}},
                           hedge::ParseOrderKind,
                           "waypoint, finish, destination or idle"});
  Check<NodeKind>({"node kind",
                   {{NodeKind::kDecision, "decision"},
                    {NodeKind::kLoneSurvivor, "lone_survivor"},
                    {NodeKind::kFinal, "final"},
                    {NodeKind::kNoSurvivor, "no_survivor"},
                    {NodeKind::kNoOpenDestination, "no_open_destination"}},
                   hedge::ParseNodeKind,
                   "decision, lone_survivor, final, no_survivor or no_open_destination"});
  Check<PlanTermination>({"termination type",
                          {{PlanTermination::kConverged, "converged"},
                           {PlanTermination::kNoConvergence, "no_convergence"},
                           {PlanTermination::kNothingToOptimise, "nothing_to_optimise"},
                           {PlanTermination::kTimeLimit, "time_limit"},
                           {PlanTermination::kCancelled, "cancelled"}},
                          hedge::ParsePlanTermination,
                          "converged, no_convergence, nothing_to_optimise, time_limit or "
                          "cancelled"});
  Check<ScheduleTermination>({"schedule termination",
                              {{ScheduleTermination::kConverged, "converged"},
                               {ScheduleTermination::kTimeLimit, "time_limit"},
                               {ScheduleTermination::kEvaluationLimit, "evaluation_limit"},
                               {ScheduleTermination::kCancelled, "cancelled"}},
                              hedge::ParseScheduleTermination,
                              "converged, time_limit, evaluation_limit or cancelled"});
  Check<SimulationTermination>({"simulation termination",
                                {{SimulationTermination::kCompleted, "completed"},
                                 {SimulationTermination::kTimeLimit, "time_limit"},
                                 {SimulationTermination::kCancelled, "cancelled"}},
                                {},
                                {}});
  Check<hedge::TowardTermination>({"toward termination",
                                   {{hedge::TowardTermination::kCompleted, "completed"},
                                    {hedge::TowardTermination::kTimeLimit, "time_limit"},
                                    {hedge::TowardTermination::kCancelled, "cancelled"}},
                                   {},
                                   {}});
  Check<Reason>({"stop reason",
                 {{Reason::kNone, "none"},
                  {Reason::kDeadline, "deadline"},
                  {Reason::kCancelled, "cancelled"}},
                 {},
                 {}});
  Check<SweepParameter>({"sweep parameter",
                         {{SweepParameter::kSurvival, "survival"},
                          {SweepParameter::kFailureRate, "failure_rate"},
                          {SweepParameter::kReward, "reward"},
                          {SweepParameter::kCheckpoint, "checkpoint"}},
                         hedge::ParseSweepParameter,
                         "survival, failure_rate, reward or checkpoint"});
  Check<ImageFormat>(
      {"image format",
       {{ImageFormat::kSvg, "svg"}, {ImageFormat::kPng, "png"}, {ImageFormat::kPdf, "pdf"}},
       hedge::ParseImageFormat,
       "svg, png or pdf"});
  Check<ScheduleFigure>({"schedule figure",
                         {{ScheduleFigure::kValueByCount, "value_by_count"},
                          {ScheduleFigure::kLandscape, "landscape"},
                          {ScheduleFigure::kHeatMap, "heat_map"}},
                         hedge::ParseScheduleFigure,
                         "value_by_count, landscape or heat_map"});
}

// The spellings before issue 23's renames stay usable for one release: the old names are the
// same storage (or the same type) as the new ones, so code written against either agrees.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"
TEST_CASE("Deprecated spellings are aliases of the new names") {
  hedge::Planner::Options planner;
  CHECK(planner.max_solve_seconds == 60.0);
  planner.max_solve_seconds = 7.5;
  CHECK(planner.max_seconds == 7.5);
  const hedge::Planner::Options copied = planner;
  CHECK(copied.max_seconds == 7.5);

  hedge::Simulator::Options simulator;
  simulator.threads = 3;
  CHECK(simulator.num_threads == 3);
  hedge::Simulator::Summary summary;
  summary.num_threads = 4;
  CHECK(summary.threads == 4);

  static_assert(std::is_same_v<hedge::TerminationType, hedge::PlanTermination>);
  CHECK(hedge::ParseTerminationType("time_limit") == hedge::PlanTermination::kTimeLimit);
}
#pragma GCC diagnostic pop

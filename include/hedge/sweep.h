// Parameter sweeps: re-plan while one robot's survival probability or failure rate, one
// destination's reward or one checkpoint's time moves across a range, and watch where a robot's
// first waypoint goes (the thesis' Figure 13 "jump", Lemma 3.2.6).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "hedge/planner.h"
#include "hedge/scenario.h"
#include "hedge/stop_condition.h"

namespace hedge {

enum class SweepParameter {
  kSurvival,     // a robot's probability of surviving to the last checkpoint, in [0, 1]
  kFailureRate,  // a robot's failure rate, >= 0
  kReward,       // a destination's reward
  kCheckpoint,   // a checkpoint's time tau_J (the others stay put)
};
std::string_view ToString(SweepParameter parameter);
// Inverse of ToString ("survival", "failure_rate", "reward", "checkpoint"); throws
// std::invalid_argument.
SweepParameter ParseSweepParameter(std::string_view text);

// `count` evenly spaced values from `low` to `high`, both included.
struct SweepRange {
  double low = 0.0;
  double high = 1.0;
  int count = 51;

  std::vector<double> Values() const;
};
// "LO:HI:N" (e.g. "0:1:51"); throws std::invalid_argument naming the text and what is wrong
// with it. The values themselves are checked by SweepSpec::IsValid.
SweepRange ParseSweepRange(std::string_view text);

struct SweepSpec {
  SweepParameter parameter = SweepParameter::kSurvival;
  // The swept robot (survival, failure rate) or destination (reward), by name; unused for
  // checkpoint sweeps.
  std::string target;
  // kCheckpoint: which checkpoint, J in [1, k] (tau_J). Every swept value must keep the
  // checkpoints strictly increasing.
  int checkpoint = 1;
  // The robot whose first waypoint is recorded. Empty: the first robot other than the swept one
  // (for reward and checkpoint sweeps, the first robot).
  std::string watched;
  SweepRange range;
  // Survival p = 0 would be an infinite failure rate: it is planned as this tiny p instead
  // (rate -ln(p) / tau_k). p = 1 is rate 0.
  double min_survival = 1e-9;
  // Bisection steps spent on each suspicious step of the watched waypoint between two
  // neighbouring values (each one plan); 0 looks for no jumps. A step is suspicious when it
  // is the largest, or more than `spike_factor` times both its neighbours.
  int jump_bisections = 30;
  // Raise it if steady but uneven moves get bisected in vain; lower it to check more steps.
  double spike_factor = 2.0;

  // True if the sweep can run on `scenario`; if not, *why (unless null) gets every problem, one
  // per line, naming the field and the value.
  bool IsValid(const Scenario& scenario, std::string* why) const;
};

struct SweepPoint {
  double parameter = 0.0;
  double expected_reward = 0.0;
  // Where the watched robot is sent at time 0 (its destination if it is sent to finish there);
  // NaN when the root is not a decision node (one robot alive, or no checkpoint).
  Eigen::Vector2d first_waypoint =
      Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
};

// A discontinuity of the watched waypoint: between `low` and `high` (bisected down to
// SweepSpec::jump_bisections steps) the waypoint leaps from `before` to `after`.
struct SweepJump {
  double low = 0.0;
  double high = 0.0;
  // Where the jump is reported: (low + high) / 2.
  double parameter() const { return 0.5 * (low + high); }
  Eigen::Vector2d before = Eigen::Vector2d::Zero();
  Eigen::Vector2d after = Eigen::Vector2d::Zero();
};

struct SweepResult {
  // The scenario as given (before any swept value is applied), and the spec.
  Scenario scenario;
  SweepSpec spec;
  // Index of the swept robot (destination for reward sweeps, checkpoint J - 1 for checkpoint
  // sweeps) and of the watched robot.
  int target = -1;
  int watched = -1;
  std::vector<SweepPoint> points;
  // Every suspicious step of the watched waypoint between neighbouring values that bisection
  // shows does not shrink (a jump, not a steep but continuous move), in increasing parameter.
  std::vector<SweepJump> jumps;
  // How many steps were bisected, jumps or not.
  int bisected_steps = 0;
  // kNone when the sweep ran to its end; else why it stopped early (the points are then the
  // values planned before the stop, the last of them planned with the search cut short).
  StopCondition::Reason stopped = StopCondition::Reason::kNone;
};

// `scenario` with the swept parameter set to `value` (survival mapped to a failure rate as
// SweepSpec::min_survival says). Throws std::invalid_argument if the spec is invalid.
Scenario ApplySweepValue(const Scenario& scenario, const SweepSpec& spec, double value);

// Called after every plan with (plans done, plans planned): the scan's N, then also each
// suspicious step's bisections once the scan shows how many (early ends of a bisection are
// counted when it ends). For a progress bar; the return value is ignored.
using SweepProgress = std::function<bool(std::int64_t done, std::int64_t total)>;

// Plans the scenario at every value of spec.range, then bisects every suspicious step. Throws
// std::invalid_argument with every problem of the spec (one per line), and whatever
// Planner::Solve throws. `stop` reaches every plan: once it fires (a deadline, or a
// cancellation from another thread), the plan under way ends within a fraction of a second
// and the sweep returns the points and jumps found so far, SweepResult::stopped saying why.
SweepResult RunSweep(const Scenario& scenario, const SweepSpec& spec,
                     const Planner::Options& options = {}, const SweepProgress& progress = {},
                     const StopCondition& stop = {});

// "parameter,expected_reward,waypoint_x,waypoint_y" and one row per point (full precision,
// "nan" for a missing waypoint); in a geodetic frame "waypoint_lat,waypoint_lon" in degrees.
std::string ToCsv(const SweepResult& sweep);

}  // namespace hedge

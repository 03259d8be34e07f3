#include "hedge/sweep.h"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <stdexcept>
#include <limits>
#include <optional>
#include <system_error>

#include "enum_names.h"

namespace hedge {
namespace {

int FindRobot(const Scenario& scenario, const std::string& name) {
  for (int i = 0; i < scenario.num_robots(); ++i) {
    if (scenario.robots[i].name == name) return i;
  }
  return -1;
}

int FindDestination(const Scenario& scenario, const std::string& name) {
  for (int j = 0; j < scenario.num_destinations(); ++j) {
    if (scenario.destinations[j].name == name) return j;
  }
  return -1;
}

bool SweepsRobot(SweepParameter parameter) {
  return parameter == SweepParameter::kSurvival || parameter == SweepParameter::kFailureRate;
}

// The watched robot's index, or -1 when there is none to watch.
int WatchedRobot(const Scenario& scenario, const SweepSpec& spec) {
  if (!spec.watched.empty()) return FindRobot(scenario, spec.watched);
  const int swept = SweepsRobot(spec.parameter) ? FindRobot(scenario, spec.target) : -1;
  for (int i = 0; i < scenario.num_robots(); ++i) {
    if (i != swept) return i;
  }
  return -1;
}

std::string JoinLines(const std::vector<std::string>& lines) {
  std::string out;
  for (const std::string& line : lines) {
    if (!out.empty()) out += '\n';
    out += line;
  }
  return out;
}

void ThrowUnlessValid(const Scenario& scenario, const SweepSpec& spec) {
  if (std::string why; !spec.IsValid(scenario, &why)) throw std::invalid_argument(why);
}

double ParseNumber(std::string_view field, std::string_view whole, std::string_view what) {
  double value = 0.0;
  const auto [end, error] = std::from_chars(field.data(), field.data() + field.size(), value);
  if (field.empty() || error != std::errc() || end != field.data() + field.size()) {
    throw std::invalid_argument(fmt::format(
        "range '{}': {} '{}' is not a number (want LO:HI:N, e.g. 0:1:51)", whole, what, field));
  }
  return value;
}

// Why tau_J cannot take every swept value (empty when it can): J out of [1, k], or a value that
// does not lie strictly between its neighbours (tau_0 = 0).
std::string CheckpointProblem(const Scenario& scenario, const SweepSpec& spec) {
  const int k = scenario.num_checkpoints();
  const int j = spec.checkpoint;
  if (j < 1 || j > k) {
    return fmt::format("checkpoint sweep: J = {} must name a checkpoint in [1, {}]", j, k);
  }
  const double before = j >= 2 ? scenario.checkpoints[j - 2] : 0.0;
  const double after = j < k ? scenario.checkpoints[j] : std::numeric_limits<double>::infinity();
  for (double value : spec.range.Values()) {
    if (!(value > before && value < after)) {
      return fmt::format(
          "checkpoint sweep: tau_{} = {} breaks the strict increase of the checkpoints (it must "
          "lie in ({}, {}){})",
          j, value, before, after,
          j >= 2 ? fmt::format(" between tau_{} and tau_{}", j - 1, j + 1)
                 : std::string(" above 0"));
    }
  }
  return "";
}

Eigen::Vector2d FirstWaypoint(const Plan& plan, int robot) {
  const BeliefNode& root = plan.tree.node(0);
  if (root.kind != NodeKind::kDecision || robot < 0 || !Contains(root.alive, robot)) {
    return Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
  }
  return plan.policy.waypoint(root.decision_index, robot);
}

// |waypoint_{i+1} - waypoint_i|, NaN where either is missing.
std::vector<double> Steps(const std::vector<SweepPoint>& points) {
  std::vector<double> steps;
  for (std::size_t i = 0; i + 1 < points.size(); ++i) {
    steps.push_back((points[i + 1].first_waypoint - points[i].first_waypoint).norm());
  }
  return steps;
}

// The steps worth bisecting, in increasing order: the largest, and every one more than
// `spike_factor` times both neighbours (a missing neighbour counts as 0). A jump in a stretch
// where the waypoint barely moves stands out against its neighbours even when a steeper but
// continuous stretch elsewhere has larger steps, as in thesis_fig14's survival sweep.
std::vector<int> SuspiciousSteps(const std::vector<SweepPoint>& points, double spike_factor) {
  const std::vector<double> steps = Steps(points);
  const int n = static_cast<int>(steps.size());
  auto at = [&](int i) { return i >= 0 && i < n && std::isfinite(steps[i]) ? steps[i] : 0.0; };
  int widest = -1;
  for (int i = 0; i < n; ++i) {
    if (std::isfinite(steps[i]) && steps[i] > 0 && (widest < 0 || steps[i] > steps[widest])) {
      widest = i;
    }
  }
  std::vector<int> suspicious;
  if (widest < 0) return suspicious;
  // Steps this much smaller than the largest are rounding, not motion.
  const double floor = 1e-9 * std::max(1.0, steps[widest]);
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(steps[i]) || !(steps[i] > floor)) continue;
    if (i == widest || steps[i] > spike_factor * std::max(at(i - 1), at(i + 1))) {
      suspicious.push_back(i);
    }
  }
  return suspicious;
}

// Bisects [low, high], keeping the half across which the waypoint moves the most, `steps`
// times. A continuous move shrinks with the interval (by about 2^-steps); a jump keeps a good
// part of its gap, and is returned.
template <typename PlanAt>
std::optional<SweepJump> Bisect(SweepPoint low, SweepPoint high, int steps, const PlanAt& plan_at) {
  const double step = (high.first_waypoint - low.first_waypoint).norm();
  const double scale = std::max(1.0, low.first_waypoint.norm());
  for (int k = 0; k < steps; ++k) {
    const SweepPoint middle = plan_at(0.5 * (low.parameter + high.parameter));
    if (!middle.first_waypoint.allFinite()) return std::nullopt;
    if ((middle.first_waypoint - low.first_waypoint).norm() >
        (middle.first_waypoint - high.first_waypoint).norm()) {
      high = middle;
    } else {
      low = middle;
    }
  }
  const double gap = (high.first_waypoint - low.first_waypoint).norm();
  if (!(gap > 0.1 * step && gap > 1e-6 * scale)) return std::nullopt;
  return SweepJump{low.parameter, high.parameter, low.first_waypoint, high.first_waypoint};
}

}  // namespace

namespace {
constexpr internal::EnumNames<SweepParameter, 4> kSweepParameterNames = {{
    {SweepParameter::kSurvival, "survival"},
    {SweepParameter::kFailureRate, "failure_rate"},
    {SweepParameter::kReward, "reward"},
    {SweepParameter::kCheckpoint, "checkpoint"},
}};
static_assert(internal::IsCompleteTable(kSweepParameterNames));
}  // namespace

std::string_view ToString(SweepParameter parameter) {
  return internal::NameOf(kSweepParameterNames, parameter);
}

SweepParameter ParseSweepParameter(std::string_view text) {
  return internal::ParseName(kSweepParameterNames, "sweep parameter", text);
}

std::vector<double> SweepRange::Values() const {
  std::vector<double> values;
  if (count <= 0) return values;
  if (count == 1) return {low};
  values.reserve(count);
  for (int i = 0; i < count; ++i) {
    // The end points exactly, so that "0:1:51" really plans p = 1.
    values.push_back(i == count - 1 ? high : low + (high - low) * i / (count - 1));
  }
  return values;
}

SweepRange ParseSweepRange(std::string_view text) {
  std::vector<std::string_view> fields;
  std::size_t begin = 0;
  while (true) {
    const std::size_t colon = text.find(':', begin);
    fields.push_back(text.substr(begin, colon == std::string_view::npos ? colon : colon - begin));
    if (colon == std::string_view::npos) break;
    begin = colon + 1;
  }
  if (fields.size() != 3) {
    throw std::invalid_argument(fmt::format(
        "range '{}': want LO:HI:N (e.g. 0:1:51), got {} field(s)", text, fields.size()));
  }
  SweepRange range;
  range.low = ParseNumber(fields[0], text, "LO");
  range.high = ParseNumber(fields[1], text, "HI");
  const double count = ParseNumber(fields[2], text, "N");
  if (!(count >= 2 && count <= 100000 && count == std::floor(count))) {
    throw std::invalid_argument(
        fmt::format("range '{}': N = {} must be a whole number in [2, 100000]", text, fields[2]));
  }
  range.count = static_cast<int>(count);
  return range;
}

bool SweepSpec::IsValid(const Scenario& scenario, std::string* why) const {
  std::vector<std::string> problems;
  const std::string_view what = ToString(parameter);
  int robot = -1;
  if (SweepsRobot(parameter)) {
    robot = FindRobot(scenario, target);
    if (robot < 0) {
      problems.push_back(fmt::format("sweep robot '{}': no such robot in the scenario", target));
    }
  } else if (parameter == SweepParameter::kCheckpoint) {
    // Checked with the range below.
  } else if (FindDestination(scenario, target) < 0) {
    problems.push_back(
        fmt::format("sweep destination '{}': no such destination in the scenario", target));
  }
  if (!watched.empty() && FindRobot(scenario, watched) < 0) {
    problems.push_back(fmt::format("watched robot '{}': no such robot in the scenario", watched));
  }
  if (!(std::isfinite(range.low) && std::isfinite(range.high) && range.low < range.high)) {
    problems.push_back(
        fmt::format("{} range {}:{}: need finite LO < HI", what, range.low, range.high));
  }
  if (range.count < 2) {
    problems.push_back(fmt::format("{} range: N = {} must be >= 2", what, range.count));
  }
  switch (parameter) {
    case SweepParameter::kSurvival:
      if (!(range.low >= 0 && range.high <= 1)) {
        problems.push_back(fmt::format("survival range {}:{}: probabilities must lie in [0, 1]",
                                       range.low, range.high));
      }
      if (scenario.num_checkpoints() == 0) {
        problems.push_back(
            "survival sweep: the scenario has no checkpoint, so nobody can fail (sweep the "
            "failure rate or a reward instead)");
      }
      if (!(min_survival > 0 && min_survival < 1)) {
        problems.push_back(fmt::format("min_survival = {} must be in (0, 1)", min_survival));
      }
      break;
    case SweepParameter::kFailureRate:
      if (!(range.low >= 0)) {
        problems.push_back(
            fmt::format("failure_rate range {}:{}: rates must be >= 0", range.low, range.high));
      }
      break;
    case SweepParameter::kReward:
      break;
    case SweepParameter::kCheckpoint:
      if (std::string why = CheckpointProblem(scenario, *this); !why.empty()) {
        problems.push_back(std::move(why));
      }
      break;
  }
  if (jump_bisections < 0) {
    problems.push_back(fmt::format("jump_bisections = {} must be >= 0", jump_bisections));
  }
  if (!(spike_factor >= 1)) {
    problems.push_back(fmt::format("spike_factor = {} must be >= 1", spike_factor));
  }
  if (problems.empty() && WatchedRobot(scenario, *this) < 0) {
    problems.push_back("sweep: the scenario has no other robot whose waypoint to watch");
  }
  if (why != nullptr) *why = JoinLines(problems);
  return problems.empty();
}

Scenario ApplySweepValue(const Scenario& scenario, const SweepSpec& spec, double value) {
  ThrowUnlessValid(scenario, spec);
  Scenario out = scenario;
  switch (spec.parameter) {
    case SweepParameter::kSurvival: {
      // "Survives to the last checkpoint with probability p": the rate that gives p at tau_k.
      Robot& robot = out.robots[FindRobot(scenario, spec.target)];
      robot.failure_rate = value >= 1.0
                               ? 0.0
                               : FailureRateFromSurvival(std::max(value, spec.min_survival),
                                                         scenario.checkpoints.back());
      break;
    }
    case SweepParameter::kFailureRate:
      out.robots[FindRobot(scenario, spec.target)].failure_rate = value;
      break;
    case SweepParameter::kReward:
      out.destinations[FindDestination(scenario, spec.target)].reward = value;
      break;
    case SweepParameter::kCheckpoint:
      out.checkpoints[spec.checkpoint - 1] = value;
      break;
  }
  return out;
}

SweepResult RunSweep(const Scenario& scenario, const SweepSpec& spec,
                     const Planner::Options& options, const SweepProgress& progress,
                     const StopCondition& stop) {
  ThrowUnlessValid(scenario, spec);
  SweepResult result;
  result.scenario = scenario;
  result.spec = spec;
  result.target = SweepsRobot(spec.parameter) ? FindRobot(scenario, spec.target)
                  : spec.parameter == SweepParameter::kCheckpoint
                      ? spec.checkpoint - 1
                      : FindDestination(scenario, spec.target);
  result.watched = WatchedRobot(scenario, spec);
  const Planner planner(options);
  const std::vector<double> values = spec.range.Values();
  std::int64_t done = 0, total = static_cast<std::int64_t>(values.size());
  auto plan_at = [&](double value) {
    const Plan plan = planner.Solve(ApplySweepValue(scenario, spec, value), stop);
    if (progress) progress(++done, total);
    SweepPoint point;
    point.parameter = value;
    point.expected_reward = plan.evaluation.expected_reward;
    point.first_waypoint = FirstWaypoint(plan, result.watched);
    return point;
  };
  for (double value : values) {
    result.points.push_back(plan_at(value));
    if ((result.stopped = stop.Check()) != StopCondition::Reason::kNone) return result;
  }

  if (spec.jump_bisections > 0) {
    const std::vector<int> suspicious = SuspiciousSteps(result.points, spec.spike_factor);
    total += static_cast<std::int64_t>(suspicious.size()) * spec.jump_bisections;
    // A plan the stop cut short ends the bisection (as a missing waypoint does): its waypoint
    // may not be the optimum's.
    auto bisect_at = [&](double value) {
      SweepPoint point = plan_at(value);
      if (stop.ShouldStop())
        point.first_waypoint.setConstant(std::numeric_limits<double>::quiet_NaN());
      return point;
    };
    for (int i : suspicious) {
      if ((result.stopped = stop.Check()) != StopCondition::Reason::kNone) return result;
      ++result.bisected_steps;
      const std::int64_t bisection_end = done + spec.jump_bisections;
      if (std::optional<SweepJump> jump =
              Bisect(result.points[i], result.points[i + 1], spec.jump_bisections, bisect_at)) {
        result.jumps.push_back(*jump);
      }
      if ((result.stopped = stop.Check()) != StopCondition::Reason::kNone) return result;
      // A bisection that ended early (a missing waypoint) no longer counts toward the total.
      total -= bisection_end - done;
    }
  }
  return result;
}

std::string ToCsv(const SweepResult& sweep) {
  // Positions in the scenario's frame, as every other output writes them.
  const Frame& frame = sweep.scenario.frame;
  std::string out = frame.is_geodetic() ? "parameter,expected_reward,waypoint_lat,waypoint_lon\n"
                                        : "parameter,expected_reward,waypoint_x,waypoint_y\n";
  for (const SweepPoint& point : sweep.points) {
    const Eigen::Vector2d w = point.first_waypoint.allFinite()
                                  ? frame.FromPlane(point.first_waypoint)
                                  : point.first_waypoint;
    // {} prints the shortest text that reads back to the same double, and "nan" for NaN.
    out += fmt::format("{},{},{},{}\n", point.parameter, point.expected_reward, w.x(), w.y());
  }
  return out;
}

}  // namespace hedge

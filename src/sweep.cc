#include "hedge/sweep.h"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <stdexcept>
#include <system_error>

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

bool SweepsRobot(SweepParameter parameter) { return parameter != SweepParameter::kReward; }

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
  const std::vector<std::string> problems = spec.Validate(scenario);
  if (!problems.empty()) throw std::invalid_argument(JoinLines(problems));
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

Eigen::Vector2d FirstWaypoint(const Plan& plan, int robot) {
  const BeliefNode& root = plan.tree.node(0);
  if (root.kind != NodeKind::kDecision || robot < 0 || !Contains(root.alive, robot)) {
    return Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
  }
  return plan.policy.waypoint(root.decision_index, robot);
}

}  // namespace

std::string_view ToString(SweepParameter parameter) {
  switch (parameter) {
    case SweepParameter::kSurvival:
      return "survival";
    case SweepParameter::kFailureRate:
      return "failure_rate";
    case SweepParameter::kReward:
      return "reward";
  }
  return "unknown";
}

SweepParameter ParseSweepParameter(std::string_view text) {
  for (SweepParameter p :
       {SweepParameter::kSurvival, SweepParameter::kFailureRate, SweepParameter::kReward}) {
    if (text == ToString(p)) return p;
  }
  throw std::invalid_argument(
      fmt::format("unknown sweep parameter '{}' (want survival, failure_rate or reward)", text));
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

std::vector<std::string> SweepSpec::Validate(const Scenario& scenario) const {
  std::vector<std::string> problems;
  const std::string_view what = ToString(parameter);
  int robot = -1;
  if (SweepsRobot(parameter)) {
    robot = FindRobot(scenario, target);
    if (robot < 0) {
      problems.push_back(fmt::format("sweep robot '{}': no such robot in the scenario", target));
    }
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
  }
  if (jump_bisections < 0) {
    problems.push_back(fmt::format("jump_bisections = {} must be >= 0", jump_bisections));
  }
  if (problems.empty() && WatchedRobot(scenario, *this) < 0) {
    problems.push_back("sweep: the scenario has no other robot whose waypoint to watch");
  }
  return problems;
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
  }
  return out;
}

SweepResult RunSweep(const Scenario& scenario, const SweepSpec& spec,
                     const Planner::Options& options) {
  ThrowUnlessValid(scenario, spec);
  SweepResult result;
  result.scenario = scenario;
  result.spec = spec;
  result.target = SweepsRobot(spec.parameter) ? FindRobot(scenario, spec.target)
                                              : FindDestination(scenario, spec.target);
  result.watched = WatchedRobot(scenario, spec);
  const Planner planner(options);
  auto plan_at = [&](double value) {
    const Plan plan = planner.Solve(ApplySweepValue(scenario, spec, value));
    SweepPoint point;
    point.parameter = value;
    point.expected_reward = plan.evaluation.expected_reward;
    point.first_waypoint = FirstWaypoint(plan, result.watched);
    return point;
  };
  for (double value : spec.range.Values()) result.points.push_back(plan_at(value));

  // The largest step between neighbouring values; bisect it to tell a jump (the gap stays) from
  // a steep continuous move (the gap shrinks with the interval).
  int widest = -1;
  double widest_step = 0.0;
  for (std::size_t i = 0; i + 1 < result.points.size(); ++i) {
    const double step =
        (result.points[i + 1].first_waypoint - result.points[i].first_waypoint).norm();
    if (std::isfinite(step) && step > widest_step) {
      widest_step = step;
      widest = static_cast<int>(i);
    }
  }
  if (widest < 0 || spec.jump_bisections == 0) return result;
  SweepPoint low = result.points[widest];
  SweepPoint high = result.points[widest + 1];
  for (int step = 0; step < spec.jump_bisections; ++step) {
    const SweepPoint middle = plan_at(0.5 * (low.parameter + high.parameter));
    if (!middle.first_waypoint.allFinite()) break;
    // Keep the half across which the waypoint moves the most.
    if ((middle.first_waypoint - low.first_waypoint).norm() >
        (middle.first_waypoint - high.first_waypoint).norm()) {
      high = middle;
    } else {
      low = middle;
    }
  }
  const double gap = (high.first_waypoint - low.first_waypoint).norm();
  // A continuous move would have shrunk by 2^-bisections; a jump keeps a good part of its gap.
  const double scale = std::max(1.0, result.points[widest].first_waypoint.norm());
  if (gap > 0.1 * widest_step && gap > 1e-6 * scale) {
    result.jump = SweepJump{low.parameter, high.parameter, low.first_waypoint, high.first_waypoint};
  }
  return result;
}

std::string ToCsv(const SweepResult& sweep) {
  std::string out = "parameter,expected_reward,waypoint_x,waypoint_y\n";
  for (const SweepPoint& point : sweep.points) {
    // {} prints the shortest text that reads back to the same double, and "nan" for NaN.
    out += fmt::format("{},{},{},{}\n", point.parameter, point.expected_reward,
                       point.first_waypoint.x(), point.first_waypoint.y());
  }
  return out;
}

}  // namespace hedge

// Parsing a mission state from `hedge next`'s option texts (hedge/io/mission_state.h).
#include "hedge/io/mission_state.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "hedge/frame.h"
#include "hedge/io/names.h"

namespace hedge {
namespace {

// One problem: the option's texts are checked in order and the first bad one is reported, as
// each may depend on the earlier ones (a position needs its robot alive).
[[noreturn]] void Refuse(std::string problem) { throw ScenarioError({std::move(problem)}); }

// The index of `name` among `items`; refuses naming the option, the name and the known ones.
template <typename Named>
int IndexOf(const std::vector<Named>& items, std::string_view name, std::string_view option,
            std::string_view value, std::string_view kind) {
  std::vector<std::string_view> names;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (items[i].name == name) return static_cast<int>(i);
    names.push_back(items[i].name);
  }
  const auto nearest = NearestName(name, names);
  Refuse(fmt::format("{} {}: unknown {} '{}'{} (the scenario has {})", option, value, kind, name,
                     nearest ? fmt::format(", did you mean '{}'?", *nearest) : "",
                     fmt::join(names, ", ")));
}

// "X,Y" as a point; refuses naming the option's value.
Eigen::Vector2d ParsePoint(const std::string& text, const std::string& value) {
  const auto refuse = [&] {
    Refuse(fmt::format("--position {}: '{}' is not X,Y (two finite numbers)", value, text));
  };
  const std::size_t comma = text.find(',');
  auto number = [&](const std::string& part) {
    char* end = nullptr;
    errno = 0;
    const double x = std::strtod(part.c_str(), &end);
    if (part.empty() || end != part.c_str() + part.size() || errno != 0 || !std::isfinite(x)) {
      refuse();
    }
    return x;
  };
  if (comma == std::string::npos || text.find(',', comma + 1) != std::string::npos) refuse();
  return {number(text.substr(0, comma)), number(text.substr(comma + 1))};
}

// "NAME=VALUE" split at the first '='; refuses naming the option and the text.
std::pair<std::string, std::string> SplitAssignment(const std::string& text,
                                                    std::string_view option,
                                                    std::string_view form) {
  const std::size_t equals = text.find('=');
  if (equals == std::string::npos || equals == 0) {
    Refuse(fmt::format("{} {}: expected {}", option, text, form));
  }
  return {text.substr(0, equals), text.substr(equals + 1)};
}

// Each robot's status by --alive and --finished (kAlive: alive and unfinished), with the
// destination each finished robot finished and the destinations closed (a finished robot's
// among them).
enum class Status { kDead, kAlive, kFinished };
struct Statuses {
  std::vector<Status> robot;
  std::vector<int> finished_at;  // per robot, -1 unless finished
  std::vector<bool> closed;      // per destination
};

Statuses ParseStatuses(const Scenario& s, const MissionStateText& text) {
  const int n = s.num_robots();
  Statuses result{std::vector<Status>(n, Status::kDead), std::vector<int>(n, -1),
                  std::vector<bool>(s.num_destinations(), false)};
  std::vector<Status>& status = result.robot;
  if (text.alive.empty()) {
    if (text.at != 0) {
      Refuse(fmt::format("--at {}: give --alive (the robots alive and unfinished, or - for none)",
                         text.at));
    }
    std::fill(status.begin(), status.end(), Status::kAlive);
  }
  for (const std::string& name : text.alive) {
    if (name == "-") continue;
    const int r = IndexOf(s.robots, name, "--alive", name, "robot");
    if (status[r] == Status::kAlive) Refuse(fmt::format("--alive {}: listed twice", name));
    status[r] = Status::kAlive;
  }
  for (const std::string& item : text.finished) {
    const auto [robot, destination] = SplitAssignment(item, "--finished", "ROBOT=DESTINATION");
    const int r = IndexOf(s.robots, robot, "--finished", item, "robot");
    const int d = IndexOf(s.destinations, destination, "--finished", item, "destination");
    if (status[r] == Status::kAlive) {
      Refuse(fmt::format("--finished {}: {} is also in --alive (alive means unfinished)", item,
                         robot));
    }
    if (status[r] == Status::kFinished)
      Refuse(fmt::format("--finished {}: {} finished twice", item, robot));
    for (int other = 0; other < n; ++other) {
      if (result.finished_at[other] == d) {
        Refuse(fmt::format("--finished {}: {} was finished by {} already", item, destination,
                           s.robots[other].name));
      }
    }
    status[r] = Status::kFinished;
    result.finished_at[r] = d;
    result.closed[d] = true;  // a finished destination is closed
  }
  for (const std::string& name : text.closed) {
    result.closed[IndexOf(s.destinations, name, "--closed", name, "destination")] = true;
  }
  return result;
}

// Sets state->positions from --position (the starts elsewhere); returns which robots it named.
std::vector<bool> ParsePositions(const Scenario& s, const MissionStateText& text,
                                 const std::vector<Status>& status, MissionState* state) {
  std::vector<bool> named(s.num_robots(), false);
  for (const Robot& robot : s.robots) state->positions.push_back(robot.start);
  for (const std::string& item : text.positions) {
    const auto [robot, point] = SplitAssignment(item, "--position", "ROBOT=X,Y");
    const int r = IndexOf(s.robots, robot, "--position", item, "robot");
    if (status[r] != Status::kAlive) {
      Refuse(fmt::format("--position {}: {} is not in --alive (only alive robots have positions)",
                         item, robot));
    }
    if (named[r]) Refuse(fmt::format("--position {}: {} is given twice", item, robot));
    // In the scenario's frame: [lat, lon] for a geodetic one.
    const Eigen::Vector2d written = ParsePoint(point, item);
    if (std::string why; !IsValidPosition(s.frame, written, &why)) {
      Refuse(fmt::format("--position {}: {}", item, why));
    }
    state->positions[r] = s.frame.ToPlane(written);
    // The scenario's coordinate rule (docs/robustness.md, "Magnitudes"): the remaining mission
    // starts the robot there, and must be a valid scenario.
    if (state->positions[r].cwiseAbs().maxCoeff() > 1e12) {
      Refuse(fmt::format("--position {}: coordinates must be between -1e12 and 1e12", item));
    }
    named[r] = true;
  }
  return named;
}

}  // namespace

MissionState ParseMissionState(const Scenario& s, const MissionStateText& text,
                               std::vector<bool>* given) {
  const int k = s.num_checkpoints();
  if (text.at < 0 || text.at > k) {
    Refuse(fmt::format("--at {}: {} (the scenario has {}: --at 0 to {})", text.at,
                       text.at < 0 ? "before the start" : "past the last checkpoint", k, k));
  }
  MissionState state;
  state.checkpoint = text.at;
  const Statuses statuses = ParseStatuses(s, text);
  for (int r = 0; r < s.num_robots(); ++r) {
    if (statuses.robot[r] == Status::kAlive) state.alive.push_back(r);
    if (statuses.robot[r] == Status::kFinished)
      state.finished.emplace_back(r, statuses.finished_at[r]);
  }
  for (int d = 0; d < s.num_destinations(); ++d) {
    if (statuses.closed[d]) state.closed.push_back(d);
  }
  std::vector<bool> named = ParsePositions(s, text, statuses.robot, &state);
  if (given != nullptr) *given = std::move(named);
  return state;
}

}  // namespace hedge

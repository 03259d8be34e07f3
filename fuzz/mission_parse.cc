// libFuzzer target: the mission-state parser (tools/fuzz mission_parse), what `hedge next`
// reads its --at/--alive/--finished/--closed/--position options with. The bytes are option
// lines, split the way CLI11 splits them:
//   --geodetic            (parse against the geodetic scenario instead of the planar one)
//   --at 2
//   --alive r1,r3         (--alive, --finished, --closed: comma-separated, repeatable)
//   --finished r2=d1
//   --closed d3
//   --position r1=4.5,-2  (one ROBOT=X,Y per line)
// hedge::ParseMissionState must either return a state or throw ScenarioError with one
// one-line problem, and nothing else. What it returns is checked for shape, for surviving
// MissionState::IsValid and Remaining (what hedge next does with it next), and for reading
// back from its own text to the same robots and destinations.
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>
#include <vector>

#include <fmt/format.h>

#include "fuzz_support.h"
#include "hedge/io/mission_state.h"
#include "hedge/io/scenario_file.h"
#include "hedge/mission.h"

namespace {

// Three robots, three destinations, three checkpoints: every status and name clash fits.
constexpr std::string_view kPlanar = R"(name: fuzz-mission
checkpoints: [2.0, 4.0, 6.0]
robots:
  - {name: r1, start: [0.0, 0.0], failure_rate: 0.1}
  - {name: r2, start: [5.0, 0.0], failure_rate: 0.1}
  - {name: r3, start: [0.0, 5.0], failure_rate: 0.1}
destinations:
  - {name: d1, position: [10.0, 0.0], reward: 20.0}
  - {name: d2, position: [0.0, 10.0], reward: 20.0}
  - {name: d3, position: [10.0, 10.0], reward: 20.0}
)";
// A geodetic frame: positions are [lat, lon], checked for range and projected.
constexpr std::string_view kGeodetic = R"(name: fuzz-mission-geodetic
frame: {type: geodetic, origin: [38.40640, -110.79190]}
checkpoints: [600.0, 1200.0]
robots:
  - {name: r1, start: [38.40640, -110.79190], speed: 1.2, failure_rate: 0.0001}
  - {name: r2, start: [38.40610, -110.79110], speed: 1.0, failure_rate: 0.0001}
destinations:
  - {name: d1, position: [38.42010, -110.78950], reward: 4000.0}
  - {name: d2, position: [38.40420, -110.77020], reward: 5000.0}
)";

void SplitInto(std::string_view value, std::vector<std::string>& out) {
  for (std::size_t from = 0;;) {
    const std::size_t comma = value.find(',', from);
    out.emplace_back(value.substr(from, comma == std::string_view::npos ? comma : comma - from));
    if (comma == std::string_view::npos) return;
    from = comma + 1;
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using hedge::fuzz::Require;
  static const hedge::Scenario planar = hedge::ParseScenario(kPlanar, "planar");
  static const hedge::Scenario geodetic = hedge::ParseScenario(kGeodetic, "geodetic");
  const std::string_view input(reinterpret_cast<const char*>(data), size);

  hedge::MissionStateText text;
  bool use_geodetic = false;
  for (std::size_t at = 0; at <= input.size();) {
    const std::size_t end = std::min(input.find('\n', at), input.size());
    const std::string_view line = input.substr(at, end - at);
    at = end + 1;
    const std::size_t space = line.find(' ');
    const std::string_view option = line.substr(0, space);
    const std::string_view value =
        space == std::string_view::npos ? std::string_view() : line.substr(space + 1);
    if (option == "--geodetic") {
      use_geodetic = true;
    } else if (option == "--at") {
      // CLI11 reads a whole number >= 0 (NonNegativeNumber); others are its usage errors. The
      // parser refuses negatives itself, so they are passed on.
      const std::string number(value);
      char* stop = nullptr;
      errno = 0;
      const long j = std::strtol(number.c_str(), &stop, 10);
      if (number.empty() || *stop != '\0' || errno != 0 || j < -1000000 || j > 1000000) continue;
      text.at = static_cast<int>(j);
    } else if (option == "--alive") {
      SplitInto(value, text.alive);
    } else if (option == "--finished") {
      SplitInto(value, text.finished);
    } else if (option == "--closed") {
      SplitInto(value, text.closed);
    } else if (option == "--position") {
      text.positions.emplace_back(value);
    }
  }
  const hedge::Scenario& scenario = use_geodetic ? geodetic : planar;

  hedge::MissionState state;
  std::vector<bool> given;
  try {
    state = hedge::ParseMissionState(scenario, text, &given);
  } catch (const hedge::ScenarioError& e) {
    Require(e.problems().size() == 1, "ParseMissionState refused with other than one problem");
    hedge::fuzz::RequireOneLine(e.problems().front(), "a problem");
    Require(e.problems().front().starts_with("--"),
            "the problem does not name the option: " + e.problems().front());
    return 0;
  }
  // Any other exception escapes: libFuzzer reports it as a crash, with the input.
  const int n = scenario.num_robots();
  const int m = scenario.num_destinations();
  Require(state.checkpoint >= 0 && state.checkpoint <= scenario.num_checkpoints(),
          "checkpoint out of range");
  Require(static_cast<int>(state.positions.size()) == n && static_cast<int>(given.size()) == n,
          "positions or given not one per robot");
  Require(std::is_sorted(state.alive.begin(), state.alive.end()) &&
              std::is_sorted(state.finished.begin(), state.finished.end()) &&
              std::is_sorted(state.closed.begin(), state.closed.end()),
          "indices not ascending");
  for (int r : state.alive) Require(r >= 0 && r < n, "alive index out of range");
  for (int d : state.closed) Require(d >= 0 && d < m, "closed index out of range");
  for (const auto& [r, d] : state.finished) {
    Require(r >= 0 && r < n && d >= 0 && d < m, "finished index out of range");
    Require(!std::binary_search(state.alive.begin(), state.alive.end(), r),
            "a robot both alive and finished");
    Require(std::binary_search(state.closed.begin(), state.closed.end(), d),
            "a finished destination is not closed");
  }
  for (int r = 0; r < n; ++r) {
    Require(std::isfinite(state.positions[r].x()) && std::isfinite(state.positions[r].y()),
            "a position is not finite");
    Require(!given[r] || std::binary_search(state.alive.begin(), state.alive.end(), r),
            "a position given for a robot that is not alive");
  }
  // hedge next's next steps must refuse or work, never crash.
  std::string why;
  if (state.IsValid(scenario, &why)) {
    try {
      const hedge::RemainingMission remaining = hedge::Remaining(scenario, state);
      Require(remaining.Empty() || remaining.scenario.IsValid(&why),
              "the remaining mission is not a valid scenario: " + why);
    } catch (const hedge::ScenarioError& e) {
      for (const std::string& problem : e.problems()) {
        hedge::fuzz::RequireOneLine(problem, "a Remaining problem");
      }
    }
  }
  // The state's own text reads back to the same robots and destinations.
  hedge::MissionStateText again;
  again.at = state.checkpoint;
  again.alive.push_back("-");
  for (int r : state.alive) again.alive.push_back(scenario.robots[r].name);
  for (const auto& [r, d] : state.finished) {
    again.finished.push_back(scenario.robots[r].name + "=" + scenario.destinations[d].name);
  }
  for (int d : state.closed) again.closed.push_back(scenario.destinations[d].name);
  const hedge::MissionState reread = hedge::ParseMissionState(scenario, again);
  Require(reread.alive == state.alive && reread.finished == state.finished &&
              reread.closed == state.closed && reread.checkpoint == state.checkpoint,
          "the state's own text reads back to another state");
  return 0;
}

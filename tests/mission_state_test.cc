// hedge/io/mission_state.h: a mission state from hedge next's option texts. The expected states
// are read off the texts themselves (names to indices in the scenario's order).
#include "hedge/io/mission_state.h"

#include <string>
#include <utility>
#include <vector>

#include <doctest/doctest.h>

#include "hedge/io/scenario_file.h"

namespace {

hedge::Scenario Planar() {
  return hedge::ParseScenario(R"(checkpoints: [2.0, 4.0, 6.0]
robots:
  - {name: r1, start: [0.0, 0.0], failure_rate: 0.1}
  - {name: r2, start: [5.0, 0.0], failure_rate: 0.1}
  - {name: r3, start: [0.0, 5.0], failure_rate: 0.1}
destinations:
  - {name: d1, position: [10.0, 0.0], reward: 20.0}
  - {name: d2, position: [0.0, 10.0], reward: 20.0}
  - {name: d3, position: [10.0, 10.0], reward: 20.0}
)");
}

// The one problem ParseMissionState refuses `text` with ("" if it accepts it).
std::string ProblemOf(const hedge::MissionStateText& text, const hedge::Scenario& s) {
  try {
    hedge::ParseMissionState(s, text);
  } catch (const hedge::ScenarioError& e) {
    REQUIRE(e.problems().size() == 1);
    return e.problems().front();
  }
  return "";
}

}  // namespace

TEST_CASE("ParseMissionState: names to indices, positions given or the starts") {
  const hedge::Scenario s = Planar();
  hedge::MissionStateText text;
  text.at = 1;
  text.alive = {"r3", "r1"};
  text.finished = {"r2=d1"};
  text.closed = {"d3"};
  text.positions = {"r3=1.5,-2"};
  std::vector<bool> given;
  const hedge::MissionState state = hedge::ParseMissionState(s, text, &given);
  CHECK(state.checkpoint == 1);
  CHECK(state.alive == std::vector<int>{0, 2});
  CHECK(state.finished == std::vector<std::pair<int, int>>{{1, 0}});
  CHECK(state.closed == std::vector<int>{0, 2});  // d1 by its finisher, d3 given
  CHECK(given == std::vector<bool>{false, false, true});
  CHECK(state.positions[2] == Eigen::Vector2d(1.5, -2.0));
  CHECK(state.positions[0] == s.robots[0].start);

  // At the start every robot is alive unless said otherwise.
  const hedge::MissionState start = hedge::ParseMissionState(s, {});
  CHECK(start.alive == std::vector<int>{0, 1, 2});
  CHECK(start.closed.empty());
}

TEST_CASE("ParseMissionState: every refusal is a ScenarioError naming the option and the value") {
  const hedge::Scenario s = Planar();
  auto with = [](auto change) {
    hedge::MissionStateText text;
    text.at = 1;
    text.alive = {"r1"};
    change(text);
    return text;
  };
  CHECK(ProblemOf(with([](auto& t) { t.at = 4; }), s) ==
        "--at 4: past the last checkpoint (the scenario has 3: --at 0 to 3)");
  CHECK(ProblemOf(with([](auto& t) { t.at = -1; }), s).starts_with("--at -1: before the start"));
  CHECK(ProblemOf(with([](auto& t) { t.alive.clear(); }), s).starts_with("--at 1: give --alive"));
  CHECK(ProblemOf(with([](auto& t) { t.alive = {"r4"}; }), s) ==
        "--alive r4: unknown robot 'r4', did you mean 'r1'? (the scenario has r1, r2, r3)");
  CHECK(ProblemOf(with([](auto& t) { t.alive = {"r1", "r1"}; }), s) == "--alive r1: listed twice");
  CHECK(ProblemOf(with([](auto& t) { t.finished = {"r2"}; }), s) ==
        "--finished r2: expected ROBOT=DESTINATION");
  CHECK(ProblemOf(with([](auto& t) { t.finished = {"r1=d1"}; }), s)
            .starts_with("--finished r1=d1: r1 is also in --alive"));
  CHECK(ProblemOf(with([](auto& t) {
                    t.finished = {"r2=d1", "r3=d1"};
                  }),
                  s) == "--finished r3=d1: d1 was finished by r2 already");
  CHECK(ProblemOf(with([](auto& t) { t.closed = {"d9"}; }), s)
            .starts_with("--closed d9: unknown destination 'd9'"));
  CHECK(ProblemOf(with([](auto& t) { t.positions = {"r2=1,1"}; }), s)
            .starts_with("--position r2=1,1: r2 is not in --alive"));
  for (const char* bad :
       {"r1=1", "r1=1,2,3", "r1=a,2", "r1=1,inf", "r1=nan,0", "r1=1e400,0", "r1=,"}) {
    CAPTURE(bad);
    CHECK(ProblemOf(with([&](auto& t) { t.positions = {bad}; }), s)
              .starts_with(std::string("--position ") + bad + ": '"));
  }
  CHECK(ProblemOf(with([](auto& t) {
                    t.positions = {"r1=1,1", "r1=2,2"};
                  }),
                  s) == "--position r1=2,2: r1 is given twice");
}

TEST_CASE("ParseMissionState: a geodetic scenario's positions are [lat, lon], range-checked") {
  const hedge::Scenario s = hedge::ParseScenario(R"(frame: {type: geodetic, origin: [38.4, -110.8]}
checkpoints: [600.0]
robots:
  - {name: a, start: [38.4, -110.8], failure_rate: 0.0001}
destinations:
  - {name: site, position: [38.41, -110.8], reward: 100.0}
)");
  hedge::MissionStateText text;
  text.at = 1;
  text.alive = {"a"};
  text.positions = {"a=38.4,-110.8"};
  const hedge::MissionState state = hedge::ParseMissionState(s, text);
  // The origin projects to the plane's origin.
  CHECK(state.positions[0].norm() < 1e-6);
  text.positions = {"a=91,0"};
  CHECK(ProblemOf(text, s).starts_with("--position a=91,0: "));
}

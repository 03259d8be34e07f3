#include "hedge/io/scenario_file.h"
#include "hedge/scenario.h"
#include "hedge/belief_tree.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <doctest/doctest.h>

#ifndef HEDGE_SCENARIO_DIR
#define HEDGE_SCENARIO_DIR "scenarios"
#endif

#include "test_support.h"

namespace {

using hedge::ParseScenario;

// A valid two-robot scenario; tests replace one line of it to make exactly one thing wrong.
constexpr std::string_view kValid = R"(
checkpoints: [5.0]
robots:
  - name: r1
    start: [0.0, 10.0]
    failure_rate: 0.1
  - name: r2
    start: [10.0, 10.0]
    failure_rate: 0.2
destinations:
  - name: d1
    position: [-10.0, 0.0]
    reward: 10.0
  - name: d2
    position: [10.0, 0.0]
    reward: 15.0
)";

// kValid with the first occurrence of `from` replaced by `to`.
std::string Edit(std::string_view from, std::string_view to) {
  return hedge::test::Edit(kValid, from, to);
}

std::vector<std::string> ProblemsOf(const std::string& text, std::string_view source = "<string>") {
  return hedge::test::ProblemsOf(text, source);
}

std::string OnlyProblemOf(const std::string& text) {
  return hedge::test::OnlyProblemOf(text, "<string>");
}

bool Contains(const std::vector<std::string>& problems, std::string_view message) {
  return std::find(problems.begin(), problems.end(), message) != problems.end();
}

hedge::Scenario ValidInMemory() {
  hedge::Scenario s;
  s.checkpoints = {3.0, 6.0};
  s.robots = {{"r1", {0.0, 10.0}, 1.0, std::log(2.0) / 6.0},
              {"r2", {10.0, 10.0}, 1.0, std::log(10.0 / 3.0) / 6.0}};
  s.destinations = {{"d1", {-10.0, 0.0}, 10.0}, {"d2", {10.0, 0.0}, 15.0}};
  return s;
}

std::string ScenarioPath(std::string_view file) {
  return (std::filesystem::path(HEDGE_SCENARIO_DIR) / file).string();
}

}  // namespace

TEST_CASE("ParseScenario: reads every field and fills the optional ones with defaults") {
  const hedge::Scenario s = ParseScenario(kValid);
  CHECK(s.name == "");
  CHECK(s.time_cost == 1.0);
  CHECK(s.checkpoints == std::vector<double>{5.0});
  REQUIRE(s.num_robots() == 2);
  CHECK(s.robots[0].name == "r1");
  CHECK(s.robots[0].start == Eigen::Vector2d(0.0, 10.0));
  CHECK(s.robots[0].speed == 1.0);
  CHECK(s.robots[0].failure_rate == 0.1);
  CHECK(s.robots[1].name == "r2");
  CHECK(s.robots[1].start == Eigen::Vector2d(10.0, 10.0));
  CHECK(s.robots[1].failure_rate == 0.2);
  REQUIRE(s.num_destinations() == 2);
  CHECK(s.destinations[0].name == "d1");
  CHECK(s.destinations[0].position == Eigen::Vector2d(-10.0, 0.0));
  CHECK(s.destinations[0].reward == 10.0);
  CHECK(s.destinations[1].name == "d2");
  CHECK(s.destinations[1].reward == 15.0);
}

TEST_CASE("ParseScenario: reads name, time_cost and speed when given") {
  std::string text = "name: trial\ntime_cost: 2.5\n" +
                     Edit("failure_rate: 0.2", "failure_rate: 0.2\n    speed: 3");
  const hedge::Scenario s = ParseScenario(text);
  CHECK(s.name == "trial");
  CHECK(s.time_cost == 2.5);
  CHECK(s.robots[0].speed == 1.0);
  CHECK(s.robots[1].speed == 3.0);
}

TEST_CASE("ParseScenario: accepts no checkpoints and a zero failure rate") {
  const hedge::Scenario s = ParseScenario(Edit("checkpoints: [5.0]", "checkpoints: []"));
  CHECK(s.num_checkpoints() == 0);
  const hedge::Scenario never_fails = ParseScenario(Edit("failure_rate: 0.1", "failure_rate: 0"));
  CHECK(never_fails.robots[0].failure_rate == 0.0);
}

TEST_CASE("ParseScenario: the survival form gives failure rate -ln(p)/t") {
  const hedge::Scenario s =
      ParseScenario(Edit("failure_rate: 0.1", "survival: {probability: 0.5, time: 5}"));
  // ln(2)/5 is the thesis' rate for "survives 5 time units with probability 0.5".
  CHECK(s.robots[0].failure_rate.rate() == doctest::Approx(std::log(2.0) / 5.0).epsilon(1e-15));
  CHECK(s.robots[1].failure_rate == 0.2);

  const hedge::Scenario t = ParseScenario(
      Edit("failure_rate: 0.2", "survival:\n      probability: 0.3\n      time: 6.0"));
  CHECK(t.robots[1].failure_rate.rate() ==
        doctest::Approx(std::log(10.0 / 3.0) / 6.0).epsilon(1e-15));

  const hedge::Scenario certain =
      ParseScenario(Edit("failure_rate: 0.1", "survival: {probability: 1, time: 5}"));
  CHECK(certain.robots[0].failure_rate == 0.0);
}

TEST_CASE("FailureRateFromSurvival: -ln(p)/t, and throws naming a bad value") {
  CHECK(hedge::FailureRateFromSurvival(0.5, 5.0) ==
        doctest::Approx(std::log(2.0) / 5.0).epsilon(1e-15));
  CHECK(hedge::FailureRateFromSurvival(0.1, 5.0) ==
        doctest::Approx(std::log(10.0) / 5.0).epsilon(1e-15));
  // A sure survivor never fails; the rate is +0, not -0 (which would print as "-0").
  CHECK(hedge::FailureRateFromSurvival(1.0, 2.0) == 0.0);
  CHECK_FALSE(std::signbit(hedge::FailureRateFromSurvival(1.0, 2.0)));

  CHECK_THROWS_WITH_AS(hedge::FailureRateFromSurvival(0.0, 5.0),
                       "FailureRateFromSurvival: probability = 0 must be in (0, 1]",
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(hedge::FailureRateFromSurvival(1.5, 5.0),
                       "FailureRateFromSurvival: probability = 1.5 must be in (0, 1]",
                       std::invalid_argument);
  CHECK_THROWS_AS(hedge::FailureRateFromSurvival(std::nan(""), 5.0), std::invalid_argument);
  CHECK_THROWS_WITH_AS(hedge::FailureRateFromSurvival(0.5, 0.0),
                       "FailureRateFromSurvival: time = 0 must be finite and > 0",
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(hedge::FailureRateFromSurvival(0.5, -2.0),
                       "FailureRateFromSurvival: time = -2 must be finite and > 0",
                       std::invalid_argument);
  CHECK_THROWS_AS(hedge::FailureRateFromSurvival(0.5, std::numeric_limits<double>::infinity()),
                  std::invalid_argument);
}

TEST_CASE("Scenario::SurvivalProbability: exp(-lambda * (tau_to - tau_from)) with tau_0 = 0") {
  const hedge::Scenario s = ValidInMemory();  // tau = (3, 6), r1 rate ln(2)/6
  // r1 survives 6 units with probability 1/2, hence 3 units with probability sqrt(1/2).
  CHECK(s.SurvivalProbability(0, 0, 2) == doctest::Approx(0.5));
  CHECK(s.SurvivalProbability(0, 0, 1) == doctest::Approx(std::sqrt(0.5)));
  CHECK(s.SurvivalProbability(0, 1, 2) == doctest::Approx(std::sqrt(0.5)));
  CHECK(s.SurvivalProbability(1, 0, 2) == doctest::Approx(0.3));
  CHECK(s.SurvivalProbability(1, 1, 1) == 1.0);

  CHECK_THROWS_AS(s.SurvivalProbability(2, 0, 1), std::invalid_argument);
  CHECK_THROWS_AS(s.SurvivalProbability(-1, 0, 1), std::invalid_argument);
  CHECK_THROWS_AS(s.SurvivalProbability(0, 2, 1), std::invalid_argument);
  CHECK_THROWS_AS(s.SurvivalProbability(0, 0, 3), std::invalid_argument);
  CHECK_THROWS_AS(s.SurvivalProbability(0, -1, 1), std::invalid_argument);
}

TEST_CASE("ParseScenario: a value rule names the field and the offending value") {
  CHECK(OnlyProblemOf(Edit("failure_rate: 0.2", "failure_rate: -0.2")) ==
        "robots[1].failure_rate = -0.2: must be >= 0");
  CHECK(OnlyProblemOf(Edit("checkpoints: [5.0]", "checkpoints: [5, 3]")) ==
        "checkpoints[1] = 3: must be greater than checkpoints[0] = 5");
  CHECK(OnlyProblemOf(Edit("checkpoints: [5.0]", "checkpoints: [5, 5]")) ==
        "checkpoints[1] = 5: must be greater than checkpoints[0] = 5");
  CHECK(OnlyProblemOf(Edit("checkpoints: [5.0]", "checkpoints: [0]")) ==
        "checkpoints[0] = 0: must be > 0");
  CHECK(OnlyProblemOf("time_cost: 0\n" + std::string(kValid)) == "time_cost = 0: must be > 0");
  CHECK(OnlyProblemOf("time_cost: -1.5\n" + std::string(kValid)) ==
        "time_cost = -1.5: must be > 0");
  CHECK(OnlyProblemOf(Edit("failure_rate: 0.2", "failure_rate: 0.2\n    speed: 0")) ==
        "robots[1].speed = 0: must be > 0");
}

TEST_CASE("ParseScenario: missing required fields are named") {
  CHECK(OnlyProblemOf(Edit("    start: [0.0, 10.0]\n", "")) == "robots[0].start: missing");
  CHECK(OnlyProblemOf(Edit("    position: [10.0, 0.0]\n", "")) ==
        "destinations[1].position: missing");
  CHECK(OnlyProblemOf(Edit("    reward: 10.0\n", "")) == "destinations[0].reward: missing");
  // A missing name is reported once, not also as an empty name.
  CHECK(OnlyProblemOf(Edit("  - name: r2\n    start", "  - start")) == "robots[1].name: missing");
  CHECK(OnlyProblemOf(Edit("checkpoints: [5.0]\n", "")) == "checkpoints: missing");

  const std::string no_rate = OnlyProblemOf(Edit("    failure_rate: 0.1\n", ""));
  CHECK(no_rate.starts_with("robots[0].failure_rate: missing"));
  CHECK(no_rate.find("survival") != std::string::npos);
}

TEST_CASE("ParseScenario: missing or empty robot and destination lists") {
  const std::string robots_part = "robots:\n  - name: r1\n    start: [0, 0]\n    failure_rate: 0\n";
  const std::string destinations_part =
      "destinations:\n  - {name: d1, position: [1, 1], reward: 1}\n";
  CHECK(OnlyProblemOf("checkpoints: []\n" + destinations_part) == "robots: missing");
  CHECK(OnlyProblemOf("checkpoints: []\n" + robots_part) == "destinations: missing");
  CHECK(OnlyProblemOf("checkpoints: []\nrobots: []\n" + destinations_part)
            .starts_with("robots: must not be empty"));
  CHECK(OnlyProblemOf("checkpoints: []\ndestinations: []\n" + robots_part)
            .starts_with("destinations: must not be empty"));
}

TEST_CASE("ParseScenario: wrong node types are reported, never crash") {
  CHECK(OnlyProblemOf(Edit("start: [0.0, 10.0]", "start: [1]")) ==
        "robots[0].start = [1]: must be a list of 2 numbers");
  CHECK(OnlyProblemOf(Edit("start: [0.0, 10.0]", "start: [1, 2, 3]")) ==
        "robots[0].start = [1, 2, 3]: must be a list of 2 numbers");
  CHECK(OnlyProblemOf(Edit("start: [0.0, 10.0]", "start: [a, 1]")) ==
        "robots[0].start = [a, 1]: must be a list of 2 numbers");
  CHECK(OnlyProblemOf(Edit("start: [0.0, 10.0]", "start: {x: 1, y: 2}")) ==
        "robots[0].start = {x: 1, y: 2}: must be a list of 2 numbers");
  CHECK(OnlyProblemOf("time_cost: abc\n" + std::string(kValid)) ==
        "time_cost = abc: must be a number");
  // Quoted text is a string in YAML even when it looks like a number.
  CHECK(OnlyProblemOf("time_cost: \"2\"\n" + std::string(kValid)) ==
        "time_cost = \"2\": must be a number");
  CHECK(OnlyProblemOf("time_cost: [1]\n" + std::string(kValid)) ==
        "time_cost = [1]: must be a number");
  CHECK(OnlyProblemOf("time_cost:\n" + std::string(kValid)) ==
        "time_cost = null: must be a number");
  CHECK(OnlyProblemOf(Edit("reward: 15.0", "reward: true")) ==
        "destinations[1].reward = true: must be a number");
  CHECK(OnlyProblemOf(Edit("checkpoints: [5.0]", "checkpoints: [1, abc, 7]")) ==
        "checkpoints[1] = abc: must be a number");
  CHECK(OnlyProblemOf(Edit("checkpoints: [5.0]", "checkpoints: 5"))
            .starts_with("checkpoints = 5: must be a list of numbers"));
  CHECK(OnlyProblemOf(Edit("name: r1", "name: [a, b]")) ==
        "robots[0].name = [a, b]: must be a string");

  const std::string robots_map =
      "checkpoints: []\nrobots: {name: r1}\n"
      "destinations:\n  - {name: d1, position: [1, 1], reward: 1}\n";
  CHECK(OnlyProblemOf(robots_map) == "robots = {name: r1}: must be a list of robots");
  const std::string robot_scalar =
      "checkpoints: []\nrobots: [r1]\n"
      "destinations:\n  - {name: d1, position: [1, 1], reward: 1}\n";
  CHECK(OnlyProblemOf(robot_scalar).starts_with("robots[0] = r1: must be a map"));
}

TEST_CASE("ParseScenario: the top level must be a map") {
  const std::vector<std::string> list = ProblemsOf("[1, 2]", "exp.yaml");
  REQUIRE(list.size() == 1);
  CHECK(list[0].starts_with("exp.yaml: the top level must be a map"));
  CHECK(list[0].find("[1, 2]") != std::string::npos);

  const std::vector<std::string> scalar = ProblemsOf("hello", "exp.yaml");
  REQUIRE(scalar.size() == 1);
  CHECK(scalar[0].starts_with("exp.yaml: the top level must be a map"));

  const std::vector<std::string> empty = ProblemsOf("", "exp.yaml");
  REQUIRE(empty.size() == 1);
  CHECK(empty[0].find("empty") != std::string::npos);
}

TEST_CASE("ParseScenario: non-finite numbers are rejected") {
  CHECK(OnlyProblemOf("time_cost: .nan\n" + std::string(kValid)) ==
        "time_cost = nan: must be finite");
  CHECK(OnlyProblemOf(Edit("failure_rate: 0.1", "failure_rate: .nan")) ==
        "robots[0].failure_rate = nan: must be finite");
  CHECK(OnlyProblemOf(Edit("failure_rate: 0.1", "failure_rate: .inf")) ==
        "robots[0].failure_rate = inf: must be finite");
  CHECK(OnlyProblemOf(Edit("checkpoints: [5.0]", "checkpoints: [.inf]")) ==
        "checkpoints[0] = inf: must be finite");
  // A non-finite checkpoint does not hide an ordering mistake around it.
  CHECK(ProblemsOf(Edit("checkpoints: [5.0]", "checkpoints: [5, .nan, 3]")) ==
        std::vector<std::string>{"checkpoints[1] = nan: must be finite",
                                 "checkpoints[2] = 3: must be greater than checkpoints[0] = 5"});
  CHECK(ProblemsOf(Edit("checkpoints: [5.0]", "checkpoints: [5, abc, 3]")) ==
        std::vector<std::string>{"checkpoints[1] = abc: must be a number",
                                 "checkpoints[2] = 3: must be greater than checkpoints[0] = 5"});
  CHECK(OnlyProblemOf(Edit("start: [0.0, 10.0]", "start: [.nan, 1]")) ==
        "robots[0].start = [nan, 1]: must be finite");
  CHECK(OnlyProblemOf(Edit("position: [10.0, 0.0]", "position: [10, -.inf]")) ==
        "destinations[1].position = [10, -inf]: must be finite");
  CHECK(OnlyProblemOf(Edit("reward: 15.0", "reward: .NaN")) ==
        "destinations[1].reward = nan: must be finite");
  CHECK(OnlyProblemOf(Edit("failure_rate: 0.2", "failure_rate: 0.2\n    speed: .inf")) ==
        "robots[1].speed = inf: must be finite");
}

TEST_CASE("ParseScenario: survival form rules") {
  CHECK(OnlyProblemOf(Edit("failure_rate: 0.1", "survival: {probability: 0, time: 5}")) ==
        "robots[0].survival.probability = 0: must be in (0, 1]");
  CHECK(OnlyProblemOf(Edit("failure_rate: 0.1", "survival: {probability: 1.2, time: 5}")) ==
        "robots[0].survival.probability = 1.2: must be in (0, 1]");
  CHECK(OnlyProblemOf(Edit("failure_rate: 0.1", "survival: {probability: .nan, time: 5}")) ==
        "robots[0].survival.probability = nan: must be in (0, 1]");
  CHECK(OnlyProblemOf(Edit("failure_rate: 0.1", "survival: {probability: 0.5, time: 0}")) ==
        "robots[0].survival.time = 0: must be finite and > 0");
  CHECK(OnlyProblemOf(Edit("failure_rate: 0.1", "survival: {probability: 0.5}")) ==
        "robots[0].survival.time: missing");
  CHECK(OnlyProblemOf(Edit("failure_rate: 0.1", "survival: 0.5"))
            .starts_with("robots[0].survival = 0.5: must be a map"));
  // A typo of a required key is both unknown and missing; both are true and worth saying.
  const std::vector<std::string> typo =
      ProblemsOf(Edit("failure_rate: 0.1", "survival: {probablity: 0.5, time: 5}"));
  CHECK(typo == std::vector<std::string>{
                    "robots[0].survival.probablity: unknown key (did you mean 'probability'?)",
                    "robots[0].survival.probability: missing"});
  const std::string both = OnlyProblemOf(Edit("failure_rate: 0.1",
                                              "failure_rate: 0.1\n    survival: {probability: "
                                              "0.5, time: 5}"));
  CHECK(both == "robots[0]: give failure_rate or survival, not both");
}

TEST_CASE("ParseScenario: duplicate names, duplicate keys and too many robots") {
  CHECK(OnlyProblemOf(Edit("name: r2", "name: r1")) ==
        "robots[1].name = r1: duplicate of robots[0].name");
  CHECK(OnlyProblemOf(Edit("name: d2", "name: d1")) ==
        "destinations[1].name = d1: duplicate of destinations[0].name");
  // Robots and destinations are separate name spaces.
  CHECK_NOTHROW(ParseScenario(Edit("name: d1", "name: r1")));
  CHECK(OnlyProblemOf(Edit("name: r1", "name: \"\"")) == "robots[0].name: must not be empty");
  CHECK(OnlyProblemOf(Edit("failure_rate: 0.1", "failure_rate: 0.1\n    failure_rate: 0.3")) ==
        "robots[0].failure_rate: given more than once");

  std::string many = "checkpoints: [1]\nrobots:\n";
  for (int i = 0; i < 40; ++i) {
    many += "  - {name: r" + std::to_string(i) + ", start: [0, 0], failure_rate: 0}\n";
  }
  many += "destinations:\n  - {name: d1, position: [1, 1], reward: 1}\n";
  // 40 robots are a valid scenario (the approximate method plans them); the exact belief
  // tree refuses them, suggesting the approximate method.
  const hedge::Scenario forty = ParseScenario(many);
  CHECK(forty.num_robots() == 40);
  CHECK_THROWS_WITH_AS(hedge::BeliefTree::Build(forty),
                       doctest::Contains("40 robots, more than the 32 an exact belief tree holds"),
                       std::length_error);
  CHECK_THROWS_WITH_AS(hedge::BeliefTree::Build(forty), doctest::Contains("--method approximate"),
                       std::length_error);
}

TEST_CASE("ParseScenario: 32 robots are accepted") {
  std::string text = "checkpoints: [1]\nrobots:\n";
  for (int i = 0; i < 32; ++i) {
    text += "  - {name: r" + std::to_string(i) + ", start: [0, 0], failure_rate: 0}\n";
  }
  text += "destinations:\n  - {name: d1, position: [1, 1], reward: 1}\n";
  CHECK(ParseScenario(text).num_robots() == 32);
}

TEST_CASE("ParseScenario: unknown keys suggest the nearest valid key") {
  CHECK(OnlyProblemOf(Edit("failure_rate: 0.1", "failure_rate: 0.1\n    sped: 2")) ==
        "robots[0].sped: unknown key (did you mean 'speed'?)");
  CHECK(OnlyProblemOf(Edit("start: [10.0, 10.0]", "start: [10.0, 10.0]\n    strat: [1, 1]")) ==
        "robots[1].strat: unknown key (did you mean 'start'?)");
  CHECK(OnlyProblemOf(Edit("reward: 15.0", "reward: 15.0\n    rewrad: 1")) ==
        "destinations[1].rewrad: unknown key (did you mean 'reward'?)");
  CHECK(OnlyProblemOf("time_cots: 1\n" + std::string(kValid)) ==
        "time_cots: unknown key (did you mean 'time_cost'?)");
  // A typo of a required key is reported both as unknown and as missing: both are true.
  const std::vector<std::string> typo = ProblemsOf(Edit("checkpoints:", "checkpionts:"));
  CHECK(Contains(typo, "checkpionts: unknown key (did you mean 'checkpoints'?)"));
  CHECK(Contains(typo, "checkpoints: missing"));
  CHECK(typo.size() == 2);
  // Nothing close: list what is valid instead of a far-fetched guess.
  CHECK(OnlyProblemOf("colour: blue\n" + std::string(kValid)) ==
        "colour: unknown key (valid keys: name, time_cost, checkpoints, robots, destinations, "
        "robots_may_idle, frame)");
  CHECK(OnlyProblemOf("robots_may_idel: true\n" + std::string(kValid)) ==
        "robots_may_idel: unknown key (did you mean 'robots_may_idle'?)");
}

TEST_CASE("ParseScenario: robots_may_idle is optional, false by default, and a boolean") {
  CHECK_FALSE(ParseScenario(kValid).robots_may_idle);
  CHECK(ParseScenario("robots_may_idle: true\n" + std::string(kValid)).robots_may_idle);
  CHECK_FALSE(ParseScenario("robots_may_idle: false\n" + std::string(kValid)).robots_may_idle);
  // YAML 1.1 spellings and quoted text are not booleans in YAML 1.2: refused, not guessed.
  CHECK(OnlyProblemOf("robots_may_idle: yes\n" + std::string(kValid)) ==
        "robots_may_idle = yes: must be true or false");
  CHECK(OnlyProblemOf("robots_may_idle: \"true\"\n" + std::string(kValid)) ==
        "robots_may_idle = \"true\": must be true or false");
  CHECK(OnlyProblemOf("robots_may_idle: [true]\n" + std::string(kValid)) ==
        "robots_may_idle = [true]: must be true or false");
}

TEST_CASE("ParseScenario: reports every problem at once") {
  const std::string text = R"(
time_cost: abc
checkpoints: [5, 3]
robots:
  - name: r1
    sped: 2
    failure_rate: 0.1
  - name: r1
    start: [1]
    failure_rate: -0.2
destinations:
  - name: d1
    position: [0, .nan]
)";
  const std::vector<std::string> problems = ProblemsOf(text);
  const std::vector<std::string> expected = {
      "time_cost = abc: must be a number",
      "checkpoints[1] = 3: must be greater than checkpoints[0] = 5",
      "robots[0].sped: unknown key (did you mean 'speed'?)",
      "robots[0].start: missing",
      "robots[1].start = [1]: must be a list of 2 numbers",
      "robots[1].failure_rate = -0.2: must be >= 0",
      "robots[1].name = r1: duplicate of robots[0].name",
      "destinations[0].reward: missing",
      "destinations[0].position = [0, nan]: must be finite",
  };
  for (const std::string& message : expected) CHECK_MESSAGE(Contains(problems, message), message);
  CHECK(problems.size() == expected.size());

  // what() is the problems, one per line.
  try {
    ParseScenario(text);
    FAIL("expected a ScenarioError");
  } catch (const hedge::ScenarioError& e) {
    std::string joined;
    for (std::size_t i = 0; i < e.problems().size(); ++i) {
      joined += (i ? "\n" : "") + e.problems()[i];
    }
    CHECK(std::string(e.what()) == joined);
  }
}

TEST_CASE("ParseScenario: malformed YAML names the source, line and column") {
  // The second ':' on line 3 ("robots: a: b") is at column 10.
  const std::string text = "name: x\ntime_cost: 1\nrobots: a: b\n";
  CHECK_THROWS_WITH_AS(ParseScenario(text, "broken.yaml"),
                       doctest::Contains("broken.yaml: malformed YAML at line 3, column 10"),
                       hedge::ScenarioError);
  CHECK_THROWS_WITH_AS(ParseScenario("robots: [a, b\n"), doctest::Contains("<string>: malformed"),
                       hedge::ScenarioError);
}

TEST_CASE("ScenarioError: what() joins the problems one per line") {
  const hedge::ScenarioError error({"first", "second", "third"});
  CHECK(std::string(error.what()) == "first\nsecond\nthird");
  CHECK(error.problems() == std::vector<std::string>{"first", "second", "third"});
}

TEST_CASE("LoadScenarioFile: an unreadable file is an error naming the path") {
  const std::string path = "/nonexistent-hedge-dir/missing.yaml";
  CHECK_THROWS_WITH_AS(hedge::LoadScenarioFile(path), doctest::Contains(path.c_str()),
                       hedge::ScenarioError);
  const std::string dir = std::filesystem::temp_directory_path().string();
  CHECK_THROWS_WITH_AS(hedge::LoadScenarioFile(dir), doctest::Contains(dir.c_str()),
                       hedge::ScenarioError);
}

TEST_CASE(
    "LoadScenarioFile: names a nameless scenario after the file and its errors after the path") {
  const std::filesystem::path dir = std::filesystem::temp_directory_path();
  const std::filesystem::path good = dir / "hedge_scenario_test_unnamed.yaml";
  const std::filesystem::path bad = dir / "hedge_scenario_test_broken.yaml";
  {
    std::ofstream(good) << kValid;
    std::ofstream(bad) << "name: x\ntime_cost: 1\nrobots: a: b\n";
  }
  CHECK(hedge::LoadScenarioFile(good.string()).name == "hedge_scenario_test_unnamed");
  CHECK_THROWS_WITH_AS(hedge::LoadScenarioFile(bad.string()),
                       doctest::Contains((bad.string() + ": malformed YAML at line 3").c_str()),
                       hedge::ScenarioError);
  std::filesystem::remove(good);
  std::filesystem::remove(bad);
}

TEST_CASE("Scenario::IsValid: an in-memory scenario is checked by the same rules") {
  std::string why = "stale";
  CHECK(ValidInMemory().IsValid(&why));
  CHECK(why.empty());
  CHECK(ValidInMemory().IsValid(nullptr));

  hedge::Scenario s = ValidInMemory();
  s.time_cost = std::numeric_limits<double>::infinity();
  s.checkpoints = {6.0, 3.0};
  s.robots[0].speed = -1.0;
  s.robots[1].failure_rate = -0.2;
  s.robots[1].name = "r1";
  s.destinations[0].name = "";
  s.destinations[1].reward = std::nan("");
  CHECK_FALSE(s.IsValid(nullptr));
  const std::vector<std::string> problems = hedge::test::ScenarioProblems(s);
  const std::vector<std::string> expected = {
      "time_cost = inf: must be finite",
      "checkpoints[1] = 3: must be greater than checkpoints[0] = 6",
      "robots[0].speed = -1: must be > 0",
      "robots[1].failure_rate = -0.2: must be >= 0",
      "robots[1].name = r1: duplicate of robots[0].name",
      "destinations[0].name: must not be empty",
      "destinations[1].reward = nan: must be finite",
  };
  for (const std::string& message : expected) CHECK_MESSAGE(Contains(problems, message), message);
  CHECK(problems.size() == expected.size());

  hedge::Scenario empty;
  const std::vector<std::string> empty_problems = hedge::test::ScenarioProblems(empty);
  CHECK(empty_problems.size() == 2);
  CHECK(std::any_of(empty_problems.begin(), empty_problems.end(), [](const std::string& p) {
    return p.starts_with("robots: must not be empty");
  }));

  hedge::Scenario crowded = ValidInMemory();
  crowded.robots.resize(10001);
  for (int i = 0; i < 10001; ++i) crowded.robots[i].name = "r" + std::to_string(i);
  CHECK(hedge::test::ScenarioProblems(crowded) ==
        std::vector<std::string>{"robots: 10001 robots given, at most 10000 are supported"});
}

TEST_CASE("scenarios/: the thesis setups load with their stated rates") {
  const hedge::Scenario exp1 = hedge::LoadScenarioFile(ScenarioPath("thesis_exp1.yaml"));
  CHECK(exp1.name == "thesis-experiment-1");
  CHECK(exp1.checkpoints == std::vector<double>{5.0});
  REQUIRE(exp1.num_robots() == 2);
  REQUIRE(exp1.num_destinations() == 2);
  CHECK(exp1.robots[0].start == Eigen::Vector2d(0, 10));
  CHECK(exp1.robots[1].start == Eigen::Vector2d(10, 10));
  CHECK(exp1.destinations[0].position == Eigen::Vector2d(-10, 0));
  CHECK(exp1.destinations[1].position == Eigen::Vector2d(10, 0));
  CHECK(exp1.destinations[0].reward == 10.0);
  CHECK(exp1.destinations[1].reward == 15.0);
  for (const hedge::Robot& r : exp1.robots) {
    CHECK(r.failure_rate.rate() == doctest::Approx(std::log(2.0) / 5.0).epsilon(1e-15));
  }
  // Thesis: r1 ends at d2 after seeing r2 dead with probability 25.0%.
  CHECK(exp1.SurvivalProbability(0, 0, 1) * (1 - exp1.SurvivalProbability(1, 0, 1)) ==
        doctest::Approx(0.25));

  const hedge::Scenario exp2 = hedge::LoadScenarioFile(ScenarioPath("thesis_exp2.yaml"));
  CHECK(exp2.name == "thesis-experiment-2");
  REQUIRE(exp2.num_robots() == 2);
  CHECK(exp2.robots[0].start == Eigen::Vector2d(7, 10));
  CHECK(exp2.robots[1].start == Eigen::Vector2d(7, 10));
  CHECK(exp2.robots[0].failure_rate.rate() == doctest::Approx(std::log(10.0) / 5.0).epsilon(1e-15));
  CHECK(exp2.robots[1].failure_rate.rate() == doctest::Approx(std::log(5.0) / 5.0).epsilon(1e-15));
  // Thesis: r1 goes to d1 2.0% of the time (both alive) and switches 8.0% (r2 dead).
  CHECK(exp2.SurvivalProbability(0, 0, 1) * exp2.SurvivalProbability(1, 0, 1) ==
        doctest::Approx(0.02));
  CHECK(exp2.SurvivalProbability(0, 0, 1) * (1 - exp2.SurvivalProbability(1, 0, 1)) ==
        doctest::Approx(0.08));

  const hedge::Scenario exp3 = hedge::LoadScenarioFile(ScenarioPath("thesis_exp3.yaml"));
  CHECK(exp3.name == "thesis-experiment-3");
  CHECK(exp3.checkpoints == std::vector<double>{3.0, 6.0});
  REQUIRE(exp3.num_robots() == 2);
  CHECK(exp3.robots[0].start == Eigen::Vector2d(0, 10));
  CHECK(exp3.robots[0].failure_rate.rate() == doctest::Approx(std::log(2.0) / 6.0).epsilon(1e-15));
  CHECK(exp3.robots[1].failure_rate.rate() ==
        doctest::Approx(std::log(10.0 / 3.0) / 6.0).epsilon(1e-15));
  // Thesis: r1 survives to tau_1, sees r2 dead, survives to tau_2: 22.61%.
  CHECK(exp3.SurvivalProbability(0, 0, 1) * (1 - exp3.SurvivalProbability(1, 0, 1)) *
            exp3.SurvivalProbability(0, 1, 2) ==
        doctest::Approx(0.2261).epsilon(1e-4));

  const hedge::Scenario fig14 = hedge::LoadScenarioFile(ScenarioPath("thesis_fig14.yaml"));
  CHECK(fig14.name == "thesis-figure-14");
  CHECK(fig14.checkpoints == std::vector<double>{2.0, 3.0, 4.8, 6.0});
  REQUIRE(fig14.num_robots() == 2);
  CHECK(fig14.robots[1].failure_rate.rate() == doctest::Approx(exp3.robots[1].failure_rate.rate()));
  CHECK(fig14.robots[0].failure_rate.rate() == doctest::Approx(exp3.robots[0].failure_rate.rate()));
  CHECK(fig14.destinations[1].reward == 15.0);
}

TEST_CASE("ScenarioToYaml: the loader reads back exactly the same scenario") {
  std::mt19937 rng(7);
  std::vector<hedge::Scenario> scenarios;
  for (const std::string& file : hedge::test::ShippedScenarios()) {
    scenarios.push_back(hedge::test::LoadShipped(file));
  }
  scenarios.push_back(hedge::test::RandomScenarioWithRate(rng, 3, 4, 2, 0.1));
  hedge::Scenario awkward = scenarios.front();
  awkward.name = "a: \"quoted\" name, # not a comment, caf\u00e9";
  awkward.robots[0].name = "- r1";
  awkward.destinations[0].name = "{d}";
  awkward.destinations[0].reward = -1.0 / 3.0;
  awkward.robots[0].start = Eigen::Vector2d(1e-300, -2.5e11);
  awkward.time_cost = 1e-7;
  awkward.robots_may_idle = true;
  awkward.checkpoints.clear();
  scenarios.push_back(awkward);
  for (const hedge::Scenario& s : scenarios) {
    CAPTURE(s.name);
    const std::string text = hedge::ScenarioToYaml(s);
    CAPTURE(text);
    const hedge::Scenario back = hedge::ParseScenario(text);
    // A geodetic scenario's positions go through degrees and back: equal to nanometres.
    const auto same = [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
      return s.frame.is_geodetic() ? (a - b).norm() <= 1e-8 : a == b;
    };
    CHECK(back.frame.type == s.frame.type);
    CHECK(back.frame.origin == s.frame.origin);
    CHECK(back.name == s.name);
    CHECK(back.time_cost == s.time_cost);
    CHECK(back.checkpoints == s.checkpoints);
    CHECK(back.robots_may_idle == s.robots_may_idle);
    REQUIRE(back.num_robots() == s.num_robots());
    for (int r = 0; r < s.num_robots(); ++r) {
      CHECK(back.robots[r].name == s.robots[r].name);
      CHECK(same(back.robots[r].start, s.robots[r].start));
      CHECK(back.robots[r].speed == s.robots[r].speed);
      CHECK(back.robots[r].failure_rate == s.robots[r].failure_rate);
    }
    REQUIRE(back.num_destinations() == s.num_destinations());
    for (int d = 0; d < s.num_destinations(); ++d) {
      CHECK(back.destinations[d].name == s.destinations[d].name);
      CHECK(same(back.destinations[d].position, s.destinations[d].position));
      CHECK(back.destinations[d].reward == s.destinations[d].reward);
    }
  }
}

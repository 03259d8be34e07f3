// Input validation at the file and library boundary (issue 7): magnitude bounds, numbers out
// of the double range, several YAML documents, deep nesting, names that are not text, and
// messages that stay one printable line each. The rules shared with the first version of the
// loader are in scenario_test.cc.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <doctest/doctest.h>

#include "hedge/baselines.h"
#include "hedge/belief_tree.h"
#include "hedge/io/scenario_file.h"
#include "hedge/online_baselines.h"
#include "hedge/online_simulate.h"
#include "hedge/planner.h"
#include "hedge/scenario.h"
#include "hedge/sweep.h"

#include "test_support.h"

namespace {

using hedge::ParseScenario;

constexpr std::string_view kValid = R"(
checkpoints: [5.0]
robots:
  - name: r1
    start: [0.0, 10.0]
    failure_rate: 0.1
destinations:
  - name: d1
    position: [-10.0, 0.0]
    reward: 10.0
)";

std::string Edit(std::string_view from, std::string_view to) {
  return hedge::test::Edit(kValid, from, to);
}

std::vector<std::string> ProblemsOf(const std::string& text) {
  return hedge::test::ProblemsOf(text, "test.yaml");
}

std::string OnlyProblemOf(const std::string& text) {
  return hedge::test::OnlyProblemOf(text, "test.yaml");
}

bool Accepted(const std::string& text) {
  try {
    ParseScenario(text);
    return true;
  } catch (const hedge::ScenarioError& e) {
    MESSAGE(e.what());
    return false;
  }
}

}  // namespace

TEST_CASE("Validation: magnitudes up to 1e12 are valid, beyond are named") {
  CHECK(Accepted(Edit("start: [0.0, 10.0]", "start: [1e12, -1e12]")));
  CHECK(Accepted(Edit("start: [0.0, 10.0]", "start: [1000000, -2.5e6]")));
  CHECK(Accepted(Edit("reward: 10.0", "reward: -1e12")));
  CHECK(Accepted(Edit("checkpoints: [5.0]", "checkpoints: [1e-300, 1e12]")));
  CHECK(Accepted(Edit("failure_rate: 0.1", "failure_rate: 1e300")));
  CHECK(Accepted(Edit("failure_rate: 0.1", "failure_rate: 0.1\n    speed: 1e-12")));
  CHECK(Accepted("time_cost: 1e12\n" + std::string(kValid)));

  CHECK(OnlyProblemOf(Edit("start: [0.0, 10.0]", "start: [0, 1.5e12]")) ==
        "robots[0].start = [0, 1500000000000]: coordinates must be between -1e12 and 1e12");
  CHECK(OnlyProblemOf(Edit("position: [-10.0, 0.0]", "position: [-1e300, 0]")) ==
        "destinations[0].position = [-1e+300, 0]: coordinates must be between -1e12 and 1e12");
  CHECK(OnlyProblemOf(Edit("reward: 10.0", "reward: 2e12")) ==
        "destinations[0].reward = 2000000000000: must be between -1e12 and 1e12");
  CHECK(OnlyProblemOf(Edit("checkpoints: [5.0]", "checkpoints: [5, 1e13]")) ==
        "checkpoints[1] = 10000000000000: must be at most 1e12");
  CHECK(OnlyProblemOf("time_cost: 1e20\n" + std::string(kValid)) ==
        "time_cost = 1e+20: must be at most 1e12");
  CHECK(OnlyProblemOf(Edit("failure_rate: 0.1", "failure_rate: 0.1\n    speed: 1e-13")) ==
        "robots[0].speed = 1e-13: must be at least 1e-12");
  CHECK(OnlyProblemOf(Edit("failure_rate: 0.1", "failure_rate: 0.1\n    speed: 2e12")) ==
        "robots[0].speed = 2000000000000: must be at most 1e12");
}

TEST_CASE("Validation: the library boundary applies the same bounds") {
  hedge::Scenario s;
  s.checkpoints = {1.0};
  s.robots = {{"r", {0, 0}, 1e-20, 0.0}};
  s.destinations = {{"d", {1e15, 0}, 1.0}};
  CHECK(hedge::test::ScenarioProblems(s) ==
        std::vector<std::string>{
            "robots[0].speed = 1e-20: must be at least 1e-12",
            "destinations[0].position = [1000000000000000, 0]: coordinates must be between "
            "-1e12 and 1e12"});
  CHECK_THROWS_WITH_AS(hedge::Planner().Solve(s), doctest::Contains("robots[0].speed = 1e-20"),
                       hedge::ScenarioError);
}

TEST_CASE("Validation: every entry point that takes a scenario reports all of its problems") {
  // Two independent problems: each entry point must name both (ScenarioError, not the first
  // problem alone), so that a file can be fixed in one go whichever call found it.
  hedge::Scenario s;
  s.checkpoints = {1.0};
  s.robots = {{"r", {0, 0}, -0.5, 1.0}};
  s.destinations = {{"d", {1, 0}, std::nan("")}};
  const auto check = [&](const char* who, const auto& call) {
    INFO(who);
    try {
      call();
      FAIL("accepted an invalid scenario");
    } catch (const hedge::ScenarioError& e) {
      REQUIRE(e.problems().size() == 2);
      CHECK(e.problems()[0].starts_with("robots[0].speed = -0.5: "));
      CHECK(e.problems()[1].starts_with("destinations[0].reward = nan: "));
    }
  };
  check("BeliefTree::Build", [&] { hedge::BeliefTree::Build(s); });
  check("ReactivePolicy", [&] { hedge::ReactivePolicy(s); });
  check("FixedPolicy", [&] { hedge::FixedPolicy(s); });
  check("ReactiveMissionPolicy", [&] { hedge::ReactiveMissionPolicy{s}; });
  check("FixedMissionPolicy", [&] { hedge::FixedMissionPolicy{s}; });
  const hedge::ReactiveMissionPolicy valid_policy(hedge::test::FinisherAndBackup());
  check("OnlineSimulator", [&] { hedge::OnlineSimulator(s, valid_policy); });
  check("Planner::Solve", [&] { hedge::Planner().Solve(s); });
}

TEST_CASE("Validation: numbers beyond the range of a double") {
  CHECK(OnlyProblemOf(Edit("failure_rate: 0.1", "failure_rate: 1e400")) ==
        "robots[0].failure_rate = 1e400: must be finite (beyond the range of a double)");
  CHECK(OnlyProblemOf(Edit("reward: 10.0", "reward: -2.5E+999")) ==
        "destinations[0].reward = -2.5E+999: must be finite (beyond the range of a double)");
  CHECK(OnlyProblemOf(Edit("start: [0.0, 10.0]", "start: [0.0, 1e309]")) ==
        "robots[0].start = [0.0, 1e309]: must be finite (beyond the range of a double)");
  CHECK(Accepted(Edit("start: [0.0, 10.0]", "start: [1e-999, 10.0]")));
  // Too small to represent is zero: a valid rate, an invalid checkpoint.
  CHECK(Accepted(Edit("failure_rate: 0.1", "failure_rate: 1e-400")));
  CHECK(OnlyProblemOf(Edit("checkpoints: [5.0]", "checkpoints: [1e-400]")) ==
        "checkpoints[0] = 0: must be > 0");
  // Not numbers at all stay "must be a number".
  CHECK(OnlyProblemOf(Edit("reward: 10.0", "reward: 1e")) ==
        "destinations[0].reward = 1e: must be a number");
  CHECK(OnlyProblemOf(Edit("reward: 10.0", "reward: 0x1p3")) ==
        "destinations[0].reward = 0x1p3: must be a number");
}

TEST_CASE("Validation: exactly one YAML document") {
  CHECK(OnlyProblemOf(std::string(kValid) + "---\nname: second\n") ==
        "test.yaml: a second YAML document starts at line 12: expected one scenario per file");
  CHECK(OnlyProblemOf(std::string(kValid) + "...\n--- {name: x}\n") ==
        "test.yaml: a second YAML document starts at line 12: expected one scenario per file");
  // Markers that open or close the one document, comments and blank lines are fine.
  CHECK(Accepted("%YAML 1.2\n---\n# the scenario\n" + std::string(kValid) + "...\n"));
  CHECK(Accepted(std::string(kValid) + "---\n# nothing more\n\n"));
  CHECK(Accepted("--- " + std::string("{checkpoints: [], robots: [{name: r, start: [0, 0], "
                                      "failure_rate: 0}], destinations: [{name: d, position: "
                                      "[1, 0], reward: 1}]}\n")));
  // "---" inside a line or indented is not a marker.
  CHECK(Accepted(Edit("name: r1", "name: \"r1---\"")));
}

TEST_CASE("Validation: nesting deeper than yaml-cpp reads is named, never a stack overflow") {
  const std::string deep = "checkpoints: " + std::string(100000, '[') + std::string(100000, ']');
  CHECK(OnlyProblemOf(deep) == "test.yaml: malformed YAML: nested more than 2000 levels deep");
  std::string nested_maps = "name: ";
  for (int i = 0; i < 3000; ++i) nested_maps += "{a: ";
  nested_maps += "1" + std::string(3000, '}');
  CHECK(OnlyProblemOf(nested_maps) ==
        "test.yaml: malformed YAML: nested more than 2000 levels deep");
}

TEST_CASE("Validation: names must be printable UTF-8 text") {
  CHECK(Accepted(Edit("name: r1", "name: \"Roboter Ä — 机器人 1\"")));
  CHECK(OnlyProblemOf(Edit("name: r1", "name: \"r\\x01\"")) ==
        "robots[0].name = \"r\\x01\": must be printable UTF-8 text (no control characters)");
  CHECK(OnlyProblemOf(Edit("name: d1", "name: \"d\\n1\"")) ==
        "destinations[0].name = \"d\\n1\": must be printable UTF-8 text (no control characters)");
  CHECK(OnlyProblemOf(Edit("name: d1", "name: \"d\\u0085\"")) ==
        "destinations[0].name = \"d\\x85\": must be printable UTF-8 text (no control characters)");
  const std::vector<std::string> problems = ProblemsOf(Edit("name: r1", "name: r\xff\xfe"));
  REQUIRE(problems.size() == 1);
  CHECK(problems[0].find("robots[0].name = ") == 0);
  CHECK(problems[0].find("must be printable UTF-8 text") != std::string::npos);
  CHECK(problems[0].find('\xff') == std::string::npos);
  CHECK(OnlyProblemOf("name: \"x\\ty\"\n" + std::string(kValid)) ==
        "name = \"x\\ty\": must be printable UTF-8 text (no control characters)");
}

TEST_CASE("Validation: every message is one line of valid text, whatever the input") {
  auto check_lines = [](const std::string& text) {
    for (const std::string& problem : ProblemsOf(text)) {
      CHECK_MESSAGE(problem.find('\n') == std::string::npos, problem);
      for (unsigned char c : problem) CHECK_MESSAGE((c >= 0x20 && c != 0x7f), problem);
    }
  };
  check_lines("checkpoints: [5.0]\n\x01\x02key: 1\nrobots: \xff\xfe\n");
  check_lines(Edit("failure_rate: 0.1", "failure_rate: \"\\e\\x07\""));
  check_lines(Edit("failure_rate: 0.1", "failure_rate: [\"a\\nb\", \"\\t\"]"));
  // Found by the fuzzer: yaml-cpp's message quoted the offending character, here a NUL.
  check_lines(std::string("checkpoints: []\nrobo\0\n  \"\\\0\"", 28));
  // Found by the fuzzer: yaml-cpp's LoadAll never returned on this (its Load does).
  check_lines(
      "# Three robots ( 5decisio# Thesisn nodes#\n,  The middle robot is  -z {name: r3, "
      "start:l: {probab expe");
}

TEST_CASE("Validation: long values are cut on a character boundary") {
  const std::string long_name(100, 'x');
  const std::string problem = OnlyProblemOf(
      Edit("failure_rate: 0.1", "failure_rate: [\"" + std::string(55, 'a') + "ééééé\"]"));
  CHECK(problem.find("...") != std::string::npos);
  // Still valid UTF-8: no lone continuation byte before the "...".
  const std::size_t dots = problem.find("...");
  CHECK((static_cast<unsigned char>(problem[dots - 1]) & 0xC0) != 0xC0);
  (void)long_name;
}

// Leaves grow as 2^n per checkpoint: 20 robots with one checkpoint give 1 decision node but
// 1,048,577 nodes, so BeliefTree::Options::max_nodes bounds all nodes, not only decisions.
TEST_CASE("Resource limits: a tree with millions of leaves is refused or planned quickly") {
  hedge::Scenario s;
  s.checkpoints = {5.0};
  for (int i = 0; i < 20; ++i) {
    s.robots.push_back({"r" + std::to_string(i), {0.0, 1.0 * i}, 1.0, 0.1});
  }
  s.destinations = {{"d", {-10, 0}, 10.0}};
  const auto start = std::chrono::steady_clock::now();
  try {
    hedge::Planner().Solve(s);
  } catch (const std::length_error& e) {
    CHECK(std::string(e.what()).find("1048577") != std::string::npos);
  }
  CHECK(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() < 10.0);
}

// The one validation shape (docs/library.md): bool IsValid(..., std::string* why), every
// problem in *why one per line, and why may be null.
TEST_CASE("IsValid: a sweep spec reports every problem, one per line") {
  const hedge::Scenario s = ParseScenario(kValid);
  hedge::SweepSpec spec;
  spec.parameter = hedge::SweepParameter::kFailureRate;
  spec.target = "nobody";
  spec.jump_bisections = -1;
  std::string why;
  CHECK_FALSE(spec.IsValid(s, &why));
  const std::vector<std::string> lines = hedge::test::Lines(why);
  REQUIRE(lines.size() == 2);
  CHECK(lines[0].find("'nobody'") != std::string::npos);
  CHECK(lines[1].find("jump_bisections = -1") != std::string::npos);
  CHECK_FALSE(spec.IsValid(s, nullptr));
  CHECK_THROWS_WITH_AS(hedge::ApplySweepValue(s, spec, 0.1), why.c_str(), std::invalid_argument);
}

TEST_CASE("IsValid: the belief tree's size limits name the size and the limit") {
  // Two robots: the decision nodes are the chain where both are alive, one per checkpoint
  // before the last (docs/model.md, "The belief tree"), so k checkpoints give k of them.
  hedge::BeliefTree::Options options;
  options.max_decision_nodes = 3;
  std::string why;
  CHECK(options.IsValid(2, 3, &why));
  CHECK_FALSE(options.IsValid(2, 4, &why));
  CHECK(why.find("4 decision nodes") != std::string::npos);
  CHECK(why.find("limit of 3") != std::string::npos);
  CHECK_FALSE(options.IsValid(2, 4, nullptr));
}

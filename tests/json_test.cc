#include "hedge/io/json.h"
#include "hedge/io/scenario_file.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <doctest/doctest.h>
#include <fmt/format.h>

#include "hedge/evaluate.h"
#include "hedge/policy.h"

namespace {

hedge::Plan Experiment1Plan() {
  return hedge::Planner().Solve(
      hedge::LoadScenarioFile(std::string(HEDGE_SCENARIO_DIR) + "/thesis_exp1.yaml"));
}

}  // namespace

TEST_CASE("ToJson: has the documented keys with the plan's values") {
  const hedge::Plan plan = Experiment1Plan();
  const nlohmann::json j = hedge::ToJson(plan);
  CHECK(j.at("scenario") == "thesis-experiment-1");
  CHECK(j.at("expected_reward").get<double>() == plan.evaluation.expected_reward);
  REQUIRE(j.at("nodes").size() == static_cast<std::size_t>(plan.tree.num_nodes()));
  const nlohmann::json& root = j.at("nodes").at(0);
  CHECK(root.at("id") == 0);
  CHECK(root.at("parent").is_null());
  CHECK(root.at("checkpoint") == 0);
  CHECK(root.at("time") == 0.0);
  CHECK(root.at("probability") == 1.0);
  CHECK(root.at("alive") == nlohmann::json::array({"r1", "r2"}));
  CHECK(root.at("dead").empty());
  CHECK(root.at("finished").empty());
  CHECK(root.at("positions").at("r1") == nlohmann::json::array({0.0, 10.0}));
  // The issue's example: r2 heads straight down to (10, 5).
  CHECK(root.at("waypoints").at("r2").at(0).get<double>() == doctest::Approx(10.0).epsilon(1e-6));
  CHECK(root.at("waypoints").at("r2").at(1).get<double>() == doctest::Approx(5.0).epsilon(1e-6));
  for (const auto& node : j.at("nodes")) {
    if (node.at("id") != 0) CHECK(node.at("parent").get<int>() < node.at("id").get<int>());
  }
  CHECK(j.at("summary").at("termination") == "converged");
  CHECK(j.at("summary").at("iterations").get<int>() > 0);
  CHECK(j.at("summary").contains("solve_seconds"));
}

TEST_CASE("ToJson: outcomes carry routes with completion probabilities") {
  const hedge::Plan plan = Experiment1Plan();
  const nlohmann::json j = hedge::ToJson(plan);
  REQUIRE(j.at("outcomes").size() == 3);
  bool found = false;
  for (const auto& outcome : j.at("outcomes")) {
    const auto& node = j.at("nodes").at(outcome.at("node").get<int>());
    if (node.at("alive") != nlohmann::json::array({"r1"})) continue;
    found = true;
    CHECK(outcome.at("probability").get<double>() == doctest::Approx(0.25));
    const auto& route = outcome.at("routes").at(0);
    CHECK(route.at("robot") == "r1");
    CHECK(route.at("destination") == "d2");
    CHECK(route.at("completion_probability").get<double>() == doctest::Approx(0.25));
    // reward = M(d2) - arrival, with c = 1.
    CHECK(route.at("reward").get<double>() ==
          doctest::Approx(15.0 - route.at("arrival").get<double>()).epsilon(1e-12));
  }
  CHECK(found);
}

TEST_CASE("ToJson: round-trips through text") {
  const nlohmann::json j = hedge::ToJson(Experiment1Plan());
  CHECK(nlohmann::json::parse(j.dump()) == j);
}

TEST_CASE("WriteJson: writes the same document as ToJson, one node per line") {
  // Experiment 1 has no finishes before the last checkpoint; early_finish.yaml has some;
  // field_mdrs.yaml is geodetic. The last team's names are out of order, one needs escaping and
  // one is not ASCII, so that the objects keyed by name are sorted as nlohmann::json sorts them.
  const std::vector<std::pair<std::string, hedge::Scenario>> scenarios = {
      {"thesis_exp1",
       hedge::LoadScenarioFile(std::string(HEDGE_SCENARIO_DIR) + "/thesis_exp1.yaml")},
      {"early_finish",
       hedge::LoadScenarioFile(std::string(HEDGE_SCENARIO_DIR) + "/early_finish.yaml")},
      {"field_mdrs", hedge::LoadScenarioFile(std::string(HEDGE_SCENARIO_DIR) + "/field_mdrs.yaml")},
      {"names", hedge::ParseScenario(R"(
checkpoints: [2.0, 4.0]
robots:
  - {name: zed, start: [0.0, 0.0], failure_rate: 0.1}
  - {name: "Q\"uote\\d", start: [3.0, 0.0], failure_rate: 0.2}
  - {name: "\u00e9t\u00e9", start: [6.0, 0.0], failure_rate: 0.15}
  - {name: alpha, start: [1.0, 1.0], failure_rate: 0.05}
destinations:
  - {name: "d\"1", position: [0.0, 3.0], reward: 10.0}
  - {name: d0, position: [5.0, 3.0], reward: 12.0}
  - {name: d2, position: [9.0, 4.0], reward: 8.0}
)")}};
  for (const auto& [name, scenario] : scenarios) {
    CAPTURE(name);
    const hedge::Plan plan = hedge::Planner().Solve(scenario);
    std::ostringstream text;
    hedge::WriteJson(plan, text);
    const nlohmann::json document = hedge::ToJson(plan);
    CHECK(nlohmann::json::parse(text.str()) == document);
    // Each node and outcome on a line of its own, as nlohmann::json's dump() writes it (WriteJson
    // writes them without it).
    std::vector<std::string> expected;
    for (const char* key : {"finishes", "nodes", "outcomes"}) {
      for (const nlohmann::json& element : document.at(key)) expected.push_back(element.dump());
    }
    std::vector<std::string> written;
    std::istringstream lines(text.str());
    for (std::string line; std::getline(lines, line);) {
      if (line.rfind("    {", 0) != 0) continue;
      if (line.back() == ',') line.pop_back();
      written.push_back(line.substr(4));
    }
    REQUIRE(written.size() == plan.tree.nodes().size() + plan.evaluation.outcomes.size() +
                                  plan.evaluation.finishes.size());
    for (std::size_t e = 0; e < written.size(); ++e) {
      CAPTURE(e);
      CHECK(written[e] == expected[e]);
    }
    if (name == "early_finish") CHECK_FALSE(plan.evaluation.finishes.empty());
  }
}

namespace {

hedge::Plan PlanOf(const char* file) {
  return hedge::Planner().Solve(
      hedge::LoadScenarioFile(std::string(HEDGE_SCENARIO_DIR) + "/" + file));
}

// The message ReadPlanJson refuses `document` with; fails the test if it accepts it.
std::string RefusalOf(const nlohmann::json& document) {
  try {
    hedge::ReadPlanJson(document);
  } catch (const hedge::PlanFileError& e) {
    return e.what();
  }
  FAIL("ReadPlanJson accepted the document");
  return "";
}

}  // namespace

TEST_CASE("ToJson: input is the scenario in the scenario file's schema, at full precision") {
  const hedge::Plan plan = Experiment1Plan();
  const nlohmann::json input = hedge::ToJson(plan).at("input");
  CHECK(input.at("name") == "thesis-experiment-1");
  CHECK(input.at("time_cost") == 1.0);
  CHECK(input.at("checkpoints") == nlohmann::json::array({5.0}));
  CHECK(input.at("robots_may_idle") == false);
  const nlohmann::json& r1 = input.at("robots").at(0);
  CHECK(r1.at("name") == "r1");
  CHECK(r1.at("start") == nlohmann::json::array({0.0, 10.0}));
  CHECK(r1.at("speed") == 1.0);
  // survival {probability: 0.5, time: 5} in the file: ln(2)/5 to the last bit, through text too.
  const nlohmann::json reparsed = nlohmann::json::parse(input.dump());
  CHECK(reparsed.at("robots").at(0).at("failure_rate").get<double>() == std::log(2.0) / 5.0);
  CHECK(input.at("destinations").at(1) ==
        nlohmann::json({{"name", "d2"}, {"position", {10.0, 0.0}}, {"reward", 15.0}}));
  // The scenario file reader reads it back (JSON is YAML): the same scenario.
  const hedge::Scenario again = hedge::ParseScenario(input.dump(), "input");
  CHECK(again.robots[1].failure_rate == plan.scenario.robots[1].failure_rate);
  CHECK(again.destinations[0].position == plan.scenario.destinations[0].position);
}

TEST_CASE("ToJson: finished names each finisher's destination; a finisher's waypoint is it") {
  const hedge::Plan plan = PlanOf("early_finish.yaml");
  const nlohmann::json j = hedge::ToJson(plan);
  int finished_seen = 0, finishing_seen = 0;
  for (const nlohmann::json& node : j.at("nodes")) {
    const int id = node.at("id").get<int>();
    for (const auto& [robot, destination] : node.at("finished").items()) {
      ++finished_seen;
      // The finisher's order is on an ancestor: its "finishing" names the same destination.
      bool ordered = false;
      for (int at = plan.tree.node(id).parent; at >= 0; at = plan.tree.node(at).parent) {
        const nlohmann::json& finishing = j.at("nodes").at(at).at("finishing");
        ordered = ordered || (finishing.contains(robot) && finishing.at(robot) == destination);
      }
      CHECK_MESSAGE(ordered, "node " << id << " robot " << robot);
      // A reported destination is closed.
      const nlohmann::json& closed = node.at("closed");
      CHECK(std::find(closed.begin(), closed.end(), destination) != closed.end());
    }
    if (!node.contains("finishing")) continue;
    for (const auto& [robot, destination] : node.at("finishing").items()) {
      ++finishing_seen;
      for (const nlohmann::json& d : j.at("input").at("destinations")) {
        if (d.at("name") == destination) CHECK(node.at("waypoints").at(robot) == d.at("position"));
      }
    }
  }
  CHECK(finished_seen > 0);
  CHECK(finishing_seen > 0);
}

TEST_CASE(
    "ToJson: a node with nothing left open before the last checkpoint is no_open_destination") {
  // r1 reaches the only destination at t = 3 < tau_1 = 5 and reports it; r2 and r3 are then
  // alive with nothing open, one checkpoint before the last: not "final" (that is tau_k).
  hedge::Scenario s;
  s.name = "closed-early";
  s.checkpoints = {5.0, 10.0};
  s.robots = {
      {"r1", {0.0, 0.0}, 1.0, 0.1}, {"r2", {0.0, 30.0}, 1.0, 0.1}, {"r3", {0.0, -30.0}, 1.0, 0.1}};
  s.destinations = {{"d1", {3.0, 0.0}, 10.0}};
  hedge::PolicyTree pt = hedge::StraightPolicy(s, {0, -1, -1});
  hedge::Plan plan{s, pt.tree, pt.policy, hedge::Evaluate(s, pt.tree, pt.policy), {}, {}};
  const nlohmann::json j = hedge::ToJson(plan);
  int found = 0;
  for (const nlohmann::json& node : j.at("nodes")) {
    if (node.at("alive") == nlohmann::json::array({"r2", "r3"}) &&
        node.at("finished") == nlohmann::json({{"r1", "d1"}})) {
      ++found;
      CHECK(node.at("checkpoint") == 1);
      CHECK(node.at("kind") == "no_open_destination");
    }
    if (node.at("kind") == "final") CHECK(node.at("checkpoint") == 2);
  }
  CHECK(found == 1);
}

TEST_CASE("ReadPlanJson: rebuilds the plan from the document without planning") {
  for (const char* file :
       {"thesis_exp1.yaml", "thesis_fig14.yaml", "early_finish.yaml", "three_robots.yaml"}) {
    CAPTURE(file);
    const hedge::Plan plan = PlanOf(file);
    std::ostringstream text;
    hedge::WriteJson(plan, text);
    const hedge::Plan read = hedge::ReadPlanJson(nlohmann::json::parse(text.str()));
    CHECK(read.scenario.name == plan.scenario.name);
    CHECK(read.scenario.checkpoints == plan.scenario.checkpoints);
    REQUIRE(read.scenario.num_robots() == plan.scenario.num_robots());
    for (int i = 0; i < plan.scenario.num_robots(); ++i) {
      CHECK(read.scenario.robots[i].failure_rate == plan.scenario.robots[i].failure_rate);
      CHECK(read.scenario.robots[i].start == plan.scenario.robots[i].start);
    }
    CHECK(read.tree.num_nodes() == plan.tree.num_nodes());
    CHECK(read.tree.num_decision_nodes() == plan.tree.num_decision_nodes());
    // Every number is written at full precision, so the recomputed value is the planner's.
    CHECK(read.evaluation.expected_reward == plan.evaluation.expected_reward);
    CHECK(read.evaluation.finishes.size() == plan.evaluation.finishes.size());
    CHECK(read.summary.termination == plan.summary.termination);
    CHECK(read.summary.iterations == plan.summary.iterations);
    // Written again, the same document, apart from the timings that are read back as written.
    CHECK(hedge::ToJson(read) == hedge::ToJson(plan));
  }
}

TEST_CASE("ReadPlanJson: refuses a document whose expected reward its plan does not give") {
  const hedge::Plan plan = Experiment1Plan();
  nlohmann::json j = hedge::ToJson(plan);
  j["expected_reward"] = 1.5;
  CHECK(RefusalOf(j) == fmt::format("expected_reward in file = 1.5, recomputed = {}: the plan does "
                                    "not match its input",
                                    plan.evaluation.expected_reward));
  // A different input (r2 fails more often) gives a different value for the same waypoints.
  j = hedge::ToJson(plan);
  j["input"]["robots"][1]["failure_rate"] = 0.3;
  CHECK(RefusalOf(j).starts_with("expected_reward in file = 0.659"));
  // A waypoint moved within reach changes the value too.
  j = hedge::ToJson(plan);
  j["nodes"][0]["waypoints"]["r1"] = nlohmann::json::array({0.0, 6.0});
  CHECK(RefusalOf(j).starts_with("expected_reward in file = 0.659"));
}

TEST_CASE("ReadPlanJson: a malformed document is refused naming the JSON path and value") {
  const nlohmann::json good = hedge::ToJson(PlanOf("early_finish.yaml"));
  auto edited = [&](auto&& edit) {
    nlohmann::json j = good;
    edit(j);
    return RefusalOf(j);
  };
  CHECK(RefusalOf(nlohmann::json::array()) == "(top level) = []: must be an object (a plan)");
  CHECK(edited([](nlohmann::json& j) { j.erase("input"); }) == "input: missing");
  CHECK(edited([](nlohmann::json& j) { j["input"]["robots"][0]["speed"] = -1; }) ==
        "input.robots[0].speed = -1: must be > 0");
  CHECK(edited([](nlohmann::json& j) { j["input"]["robots"][1].erase("start"); }) ==
        "input.robots[1].start: missing");
  CHECK(edited([](nlohmann::json& j) { j["input"]["checkpoints"][2] = "six"; }) ==
        "input.checkpoints[2] = \"six\": must be a number");
  CHECK(edited([](nlohmann::json& j) { j["nodes"][0]["waypoints"]["r2"] = "x"; }) ==
        "nodes[0].waypoints.r2 = \"x\": must be a list of 2 numbers");
  CHECK(edited([](nlohmann::json& j) { j["nodes"][0]["waypoints"].erase("r1"); }) ==
        "nodes[0].waypoints.r1: missing");
  // A tree that is not its input's says so first, then names the first difference.
  const std::string mismatch = "the plan's tree no longer matches its input";
  const std::string first = "; first difference: ";
  const std::string shorter =
      edited([](nlohmann::json& j) { j["nodes"].erase(j["nodes"].size() - 1); });
  CHECK(shorter.starts_with(mismatch));
  CHECK(shorter.find(first + "nodes: the file has") != std::string::npos);
  const std::string alive =
      edited([](nlohmann::json& j) { j["nodes"][1]["alive"] = nlohmann::json::array(); });
  CHECK(alive.starts_with(mismatch));
  CHECK(alive.find(first + "nodes[1].alive = []: the input's tree has [") != std::string::npos);
  // Issue 22: editing the checkpoints used to give "nodes[1].finishing: missing".
  const std::string moved = edited([](nlohmann::json& j) { j["input"]["checkpoints"][0] = 1.5; });
  CHECK(moved.starts_with(mismatch));
  CHECK(moved.find(first + "nodes[1].time = 2.0: the input's tree has 1.5") != std::string::npos);
  // Without its last checkpoint this tree is the same (every robot is finished or dead by
  // tau_3), so it is the recomputed value that tells.
  const std::string fewer = edited([](nlohmann::json& j) { j["input"]["checkpoints"].erase(3); });
  CHECK(fewer.find("the plan does not match its input") != std::string::npos);
  CHECK(edited([](nlohmann::json& j) { j["summary"]["termination"] = "done"; }) ==
        "summary.termination = \"done\": not a termination type of this hedge");
  CHECK(edited([](nlohmann::json& j) {
          j["nodes"][0]["waypoints"]["r1"] = {1e6, 0.0};
        }).starts_with("nodes: waypoints out of reach: node 0: robot r1 moves to a waypoint"));
  // A finish order naming a robot that is not there.
  CHECK(edited([](nlohmann::json& j) { j["nodes"][0]["finishing"]["r9"] = "near"; }) ==
        "nodes[0].finishing.r9 = \"near\": 'r9' is not a robot alive at this node");
}

TEST_CASE("ReadPlanJsonFile: names the file, and says when it is not JSON") {
  CHECK_THROWS_WITH_AS(hedge::ReadPlanJsonFile("/no/such/plan.json"),
                       "/no/such/plan.json: cannot read plan file: No such file or directory",
                       hedge::PlanFileError);
  CHECK_THROWS_WITH_AS(
      hedge::ReadPlanJsonFile(std::string(HEDGE_SCENARIO_DIR) + "/thesis_exp1.yaml"),
      doctest::Contains("thesis_exp1.yaml: not JSON: "), hedge::PlanFileError);
}

TEST_CASE("ReadPlanJsonText: a number beyond a double is 'not JSON', a PlanFileError") {
  // Found by fuzz/plan_parse (fuzz/regressions/plan_parse/): nlohmann::json reports it as
  // out_of_range, not parse_error, and it escaped the reader as a foreign exception.
  CHECK_THROWS_WITH_AS(hedge::ReadPlanJsonText(R"({"expected_reward": -1e400})"),
                       doctest::Contains("not JSON: [json.exception.out_of_range.406] number "
                                         "overflow parsing '-1e400'"),
                       hedge::PlanFileError);
  CHECK_THROWS_WITH_AS(hedge::ReadPlanJsonText("{"), doctest::Contains("not JSON: "),
                       hedge::PlanFileError);
}

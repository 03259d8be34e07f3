#include "hedge/json.h"

#include <cmath>
#include <sstream>
#include <string>

#include <doctest/doctest.h>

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
  // The example: r2 heads straight down to (10, 5).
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
  // Experiment 1 has no finishes before the last checkpoint; early_finish.yaml has some.
  for (const char* file : {"thesis_exp1.yaml", "early_finish.yaml"}) {
    const hedge::Plan plan = hedge::Planner().Solve(
        hedge::LoadScenarioFile(std::string(HEDGE_SCENARIO_DIR) + "/" + file));
    std::ostringstream text;
    hedge::WriteJson(plan, text);
    CHECK_MESSAGE(nlohmann::json::parse(text.str()) == hedge::ToJson(plan), file);
    // Each node and outcome on a line of its own.
    std::istringstream lines(text.str());
    std::size_t element_lines = 0;
    for (std::string line; std::getline(lines, line);) element_lines += line.rfind("    {", 0) == 0;
    CHECK(element_lines == plan.tree.nodes().size() + plan.evaluation.outcomes.size() +
                               plan.evaluation.finishes.size());
    if (std::string(file) == "early_finish.yaml") CHECK_FALSE(plan.evaluation.finishes.empty());
  }
}

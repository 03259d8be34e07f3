// Issue 24's properties of the plan file: written and read back, a plan is the same to the last
// bit; with any one number of its document changed, it is refused or read as what the changed
// document says (re-evaluated), never taken with the stale expected reward. Random plans of 2-5
// robots, some with early finishes, some with robots_may_idle.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include <doctest/doctest.h>
#include <nlohmann/json.hpp>

#include "hedge/bound.h"
#include "hedge/evaluate.h"
#include "hedge/io/json.h"
#include "hedge/planner.h"
#include "test_support.h"

namespace {

using Json = nlohmann::json;

// A plan's budget reduced so that a few dozen random plans take a second; the properties are
// about the file, not how good the plan is.
hedge::Planner::Options SmallBudget() {
  hedge::Planner::Options options;
  options.max_starts = 2;
  options.max_alternations = 3;
  options.max_finish_passes = 2;
  options.max_subtree_passes = 0;
  options.max_lbfgs_iterations = 50;
  options.num_threads = 1;
  return options;
}

struct RandomPlan {
  hedge::Plan plan;
  std::string description;
};

// Odd serials: 2-4 robots starting among the destinations with two checkpoints, so that some
// can finish before the last one; even serials: 2-5 robots out of reach (a fifth robot only
// with one checkpoint, its tree grows as 32 children per decision node). robots_may_idle in
// every third plan.
std::vector<RandomPlan> RandomPlans(int count) {
  std::mt19937 rng(24);
  std::vector<RandomPlan> plans;
  for (int serial = 0; serial < count; ++serial) {
    const bool early = serial % 2 == 1;
    const int n = early ? 2 + (serial / 2) % 3 : 2 + (serial / 2) % 4;
    const int m = 2 + serial % 3 / 2;
    const int k = early ? 2 : (n >= 4 ? 1 : 1 + serial % 3);
    hedge::test::RandomScenarioStyle style;
    if (early) {
      style.reach_margin = 0.0;
      style.start_low = -4.0;
      style.start_high = 4.0;
      style.min_horizon = 6.0;
      style.max_horizon = 10.0;
    }
    hedge::Scenario scenario = hedge::test::RandomScenario(rng, n, m, k, serial, style);
    scenario.robots_may_idle = serial % 3 == 2;
    plans.push_back(
        {hedge::Planner(SmallBudget()).Solve(scenario),
         hedge::test::Describe(scenario) + (scenario.robots_may_idle ? " (robots may idle)" : "")});
  }
  return plans;
}

bool SameNode(const hedge::BeliefNode& a, const hedge::BeliefNode& b) {
  return a.id == b.id && a.parent == b.parent && a.checkpoint == b.checkpoint && a.time == b.time &&
         a.probability == b.probability && a.alive == b.alive && a.dead == b.dead &&
         a.finished == b.finished && a.finishing == b.finishing && a.closed == b.closed &&
         a.kind == b.kind && a.first_child == b.first_child && a.num_children == b.num_children &&
         a.decision_index == b.decision_index;
}

// Every number of `document` with its JSON pointer, depth first.
void ForEachNumber(const Json& value, const Json::json_pointer& at,
                   const std::function<void(const Json::json_pointer&, const Json&)>& visit) {
  if (value.is_number()) {
    visit(at, value);
  } else if (value.is_array()) {
    for (std::size_t i = 0; i < value.size(); ++i) ForEachNumber(value[i], at / i, visit);
  } else if (value.is_object()) {
    for (const auto& [key, element] : value.items()) ForEachNumber(element, at / key, visit);
  }
}

// A change no tolerance for rounding absorbs: 1 for integers, 0.1% (at least 1e-6) otherwise.
Json Perturbed(const Json& value) {
  if (value.is_number_unsigned()) return value.get<std::uint64_t>() + 1;
  if (value.is_number_integer()) return value.get<std::int64_t>() + 1;
  const double x = value.get<double>();
  return x + std::max(1e-6, 1e-3 * std::abs(x));
}

}  // namespace

TEST_CASE("plan file round trip: ReadPlanJson(ToJson(plan)) is the plan, to the last bit") {
  int with_finishes = 0, with_idle = 0;
  for (const RandomPlan& random : RandomPlans(16)) {
    const hedge::Plan& plan = random.plan;
    CAPTURE(random.description);
    // Through text, as a file holds it.
    const hedge::Plan read = hedge::ReadPlanJson(Json::parse(hedge::ToJson(plan).dump()));
    REQUIRE(read.tree.num_nodes() == plan.tree.num_nodes());
    for (int id = 0; id < plan.tree.num_nodes(); ++id) {
      CAPTURE(id);
      CHECK(SameNode(read.tree.node(id), plan.tree.node(id)));
      for (int i = 0; i < plan.scenario.num_robots(); ++i) {
        CHECK(read.tree.FinishDestination(id, i) == plan.tree.FinishDestination(id, i));
        CHECK(read.tree.FinishedDestination(id, i) == plan.tree.FinishedDestination(id, i));
      }
    }
    CHECK(read.tree.decision_nodes() == plan.tree.decision_nodes());
    CHECK(read.policy.num_robots == plan.policy.num_robots);
    CHECK(read.policy.waypoints == plan.policy.waypoints);
    CHECK(read.scenario.robots_may_idle == plan.scenario.robots_may_idle);
    // Bit for bit: the document holds every number at full precision and the evaluation is
    // deterministic.
    CHECK(read.evaluation.expected_reward == plan.evaluation.expected_reward);
    bool finishes = false;
    for (const hedge::BeliefNode& node : plan.tree.nodes()) finishes |= node.finishing != 0;
    with_finishes += finishes;
    with_idle += plan.scenario.robots_may_idle;
  }
  // The sample covers what the issue asks for (else the style above needs changing).
  CHECK(with_finishes >= 3);
  CHECK(with_idle >= 3);
}

TEST_CASE("plan file round trip: the bound is read back as written, and a bad one is named") {
  const hedge::Plan planned = RandomPlans(2).front().plan;
  for (const bool sampled : {false, true}) {
    CAPTURE(sampled);
    hedge::Plan plan = planned;
    hedge::BoundOptions options;
    if (sampled) options.max_exact_patterns = 1;  // forces the sampled bound
    plan.bound = hedge::UpperBound(plan.scenario, options);
    REQUIRE(plan.bound->method == (sampled ? "clairvoyant-sampled" : "clairvoyant-exact"));
    const hedge::Plan read = hedge::ReadPlanJson(Json::parse(hedge::ToJson(plan).dump()));
    REQUIRE(read.bound.has_value());
    CHECK(read.bound->value == plan.bound->value);
    CHECK(read.bound->method == plan.bound->method);
    CHECK(read.bound->confidence == plan.bound->confidence);
    CHECK(read.bound->standard_error == plan.bound->standard_error);
    CHECK(read.bound->num_samples == plan.bound->num_samples);
    CHECK(read.bound->num_patterns == plan.bound->num_patterns);
    CHECK(read.bound->no_failure_value == plan.bound->no_failure_value);
    CHECK(read.bound->mean == doctest::Approx(plan.bound->mean).epsilon(1e-12));
    // And again: what was read writes the same document.
    CHECK(hedge::ToJson(read)["bound"] == hedge::ToJson(plan)["bound"]);
  }
  // Written without one: read without one.
  CHECK_FALSE(hedge::ReadPlanJson(Json::parse(hedge::ToJson(planned).dump())).bound.has_value());
  hedge::Plan plan = planned;
  plan.bound = hedge::UpperBound(plan.scenario);
  Json document = hedge::ToJson(plan);
  document["bound"]["method"] = "psychic";
  CHECK_THROWS_WITH_AS(hedge::ReadPlanJson(document),
                       doctest::Contains("bound.method = \"psychic\": not a bound method"),
                       hedge::PlanFileError);
  document = hedge::ToJson(plan);
  document["bound"]["confidence"] = 1.5;
  CHECK_THROWS_WITH_AS(hedge::ReadPlanJson(document),
                       doctest::Contains("bound.confidence = 1.5: must be null or 0.95"),
                       hedge::PlanFileError);
  // A level hedge does not sample at would make the rebuilt mean wrong (value - z se).
  document["bound"]["confidence"] = 0.99;
  CHECK_THROWS_WITH_AS(hedge::ReadPlanJson(document),
                       doctest::Contains("bound.confidence = 0.99: must be null or 0.95"),
                       hedge::PlanFileError);
}

TEST_CASE("plan file: any one number changed is refused or re-evaluated, never taken stale") {
  int refused = 0, accepted = 0;
  for (const RandomPlan& random : RandomPlans(8)) {
    CAPTURE(random.description);
    const Json document = hedge::ToJson(random.plan);
    ForEachNumber(document, Json::json_pointer(),
                  [&](const Json::json_pointer& at, const Json& value) {
                    const std::string where = at.to_string();
                    CAPTURE(where);
                    Json edited = document;
                    const Json changed = Perturbed(value);
                    edited[at] = changed;
                    hedge::Plan read;
                    try {
                      read = hedge::ReadPlanJson(edited);
                    } catch (const hedge::PlanFileError&) {
                      ++refused;
                      return;
                    }
                    ++accepted;
                    // Accepted: the plan read is the edited document's (written back, the changed
                    // number is there), and the file's expected reward is within the reader's
                    // tolerance of that plan's exact value, computed afresh.
                    const Json written = hedge::ToJson(read);
                    CHECK(written.at(at) == changed);
                    const double exact =
                        hedge::Evaluate(read.scenario, read.tree, read.policy).expected_reward;
                    CHECK(read.evaluation.expected_reward == exact);
                    CHECK(std::abs(edited["expected_reward"].get<double>() - exact) <=
                          1e-9 * std::max(1.0, std::abs(exact)));
                  });
  }
  MESSAGE(refused << " edited documents refused, " << accepted << " accepted");
  CHECK(refused > 0);
  CHECK(accepted > 0);  // the summary's counts and timings at least
}

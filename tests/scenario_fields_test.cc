// The scenario's field tables (src/model/scenario_fields.h) drive the YAML reader, the plan
// JSON's writer and reader: every field, set away from its default, must come back unchanged
// through each. The fields are walked from the tables themselves, so a field added to them is
// covered without editing this test (tests/python/test_api.py does the same for Python).
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <doctest/doctest.h>
#include <nlohmann/json.hpp>

#include "hedge/io/json.h"
#include "hedge/io/scenario_file.h"
#include "hedge/planner.h"
#include "model/scenario_fields.h"
#include "test_support.h"

namespace {

using hedge::internal::FieldInfo;
using hedge::internal::Fields;

// Each value moved away from where it was, staying valid for a valid scenario: names stay
// distinct, numbers grow by a quarter (checkpoints stay increasing, rates and speeds positive),
// points move, booleans flip.
template <typename T>
void PerturbRecord(T& record);
void Perturb(hedge::FrameType& value);
void Perturb(std::string& value) { value += "x"; }
void Perturb(double& value) { value = value * 1.25 + (value == 0 ? 0.125 : 0.0); }
void Perturb(bool& value) { value = !value; }
// A constant rate becomes a two-piece schedule (changing at t = 1.5), a schedule gets larger
// rates: both file forms are covered.
void Perturb(hedge::FailureRate& value) {
  if (value.IsConstant()) {
    const double rate = value.rate();
    value = hedge::FailureRate(
        {{1.5, rate * 1.25 + 0.125}, {std::numeric_limits<double>::infinity(), rate}});
  } else {
    for (hedge::RatePiece& piece : value.pieces) Perturb(piece.rate);
  }
}
void Perturb(Eigen::Vector2d& value) { value += Eigen::Vector2d(0.5, -0.25); }
// The plane becomes a geodetic frame (whose positions then pass through degrees and back).
void Perturb(hedge::FrameType& value) {
  value =
      value == hedge::FrameType::kPlane ? hedge::FrameType::kGeodetic : hedge::FrameType::kPlane;
}
void Perturb(std::vector<double>& values) {
  for (double& v : values) Perturb(v);
}
void Perturb(hedge::Frame& frame) { PerturbRecord(frame); }
template <typename T>
void Perturb(std::vector<T>& records) {
  for (T& record : records) PerturbRecord(record);
}
template <typename T>
void PerturbRecord(T& record) {
  Fields<T>::Visit([&](const FieldInfo&, auto member) { Perturb(record.*member); });
}

// Every field of `got` equals `want`'s (exactly: both paths keep full precision), each
// mismatch named by its path.
template <typename T>
void CheckSameRecord(const T& got, const T& want, const std::string& path);
template <typename V>
void CheckSame(const V& got, const V& want, const std::string& path) {
  CHECK_MESSAGE(got == want, path);
}
// Positions of a geodetic scenario go through degrees and back: equal to nanometres.
void CheckSame(const Eigen::Vector2d& got, const Eigen::Vector2d& want, const std::string& path) {
  CHECK_MESSAGE((got - want).norm() <= 1e-8,
                path << ": " << got.transpose() << " vs " << want.transpose());
}
void CheckSame(const hedge::Frame& got, const hedge::Frame& want, const std::string& path);
template <typename T>
void CheckSame(const std::vector<T>& got, const std::vector<T>& want, const std::string& path) {
  REQUIRE_MESSAGE(got.size() == want.size(), path);
  for (std::size_t i = 0; i < got.size(); ++i) {
    if constexpr (std::is_same_v<T, double>) {
      CHECK_MESSAGE(got[i] == want[i], path << "[" << i << "]");
    } else {
      CheckSameRecord(got[i], want[i], path + "[" + std::to_string(i) + "]");
    }
  }
}
template <typename T>
void CheckSameRecord(const T& got, const T& want, const std::string& path) {
  Fields<T>::Visit([&](const FieldInfo& field, auto member) {
    CheckSame(got.*member, want.*member, path + "." + std::string(field.key));
  });
}
void CheckSame(const hedge::Frame& got, const hedge::Frame& want, const std::string& path) {
  CheckSameRecord(got, want, path);
}

// Every field of `a` differs from `b`'s: the perturbation reached each one.
template <typename T>
int CountSameFields(const T& a, const T& b);
template <typename V>
int CountSame(const V& a, const V& b) {
  return a == b ? 1 : 0;
}
int CountSame(const hedge::Frame& a, const hedge::Frame& b);
template <typename T>
int CountSame(const std::vector<T>& a, const std::vector<T>& b) {
  int same = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if constexpr (std::is_same_v<T, double>) {
      same += a[i] == b[i];
    } else {
      same += CountSameFields(a[i], b[i]);
    }
  }
  return same;
}
template <typename T>
int CountSameFields(const T& a, const T& b) {
  int same = 0;
  Fields<T>::Visit([&](const FieldInfo&, auto member) { same += CountSame(a.*member, b.*member); });
  return same;
}
int CountSame(const hedge::Frame& a, const hedge::Frame& b) { return CountSameFields(a, b); }

// Two robots, two destinations, one checkpoint, no robot within reach of a destination by
// tau_1 (a small tree), idling allowed so that the flip to false is a change too.
hedge::Scenario Base() {
  hedge::Scenario s;
  s.name = "fields";
  s.time_cost = 0.8;
  s.checkpoints = {2.0};
  s.robots = {{"r1", {0.0, 10.0}, 1.0, 0.2}, {"r2", {3.0, 12.0}, 1.5, 0.1}};
  s.destinations = {{"d1", {-4.0, 0.0}, 12.0}, {"d2", {5.0, 1.0}, 9.0}};
  s.robots_may_idle = true;
  return s;
}

hedge::Scenario Perturbed() {
  const hedge::Scenario base = Base();
  hedge::Scenario s = base;
  PerturbRecord(s);
  REQUIRE(CountSameFields(s, base) == 0);
  std::string why;
  REQUIRE_MESSAGE(s.IsValid(&why), why);
  return s;
}

template <typename T>
std::vector<std::string> TableKeys() {
  std::vector<std::string> keys;
  Fields<T>::Visit([&](const FieldInfo& field, auto) { keys.emplace_back(field.key); });
  return keys;
}

std::vector<std::string> JsonKeys(const nlohmann::json& object) {
  std::vector<std::string> keys;
  for (const auto& [key, value] : object.items()) keys.push_back(key);
  std::sort(keys.begin(), keys.end());
  return keys;
}

template <typename T>
std::vector<std::string> SortedTableKeys() {
  std::vector<std::string> keys = TableKeys<T>();
  std::sort(keys.begin(), keys.end());
  return keys;
}

}  // namespace

TEST_CASE("every field of the tables round-trips through the scenario file (YAML)") {
  const hedge::Scenario s = Perturbed();
  const std::string yaml = hedge::test::ScenarioYaml(s);
  INFO(yaml);
  CheckSameRecord(hedge::ParseScenario(yaml, "fields.yaml"), s, "scenario");
}

TEST_CASE("every field of the tables round-trips through a plan's JSON input") {
  const hedge::Scenario s = Perturbed();
  const hedge::Plan plan = hedge::Planner().Solve(s);
  const nlohmann::json document = hedge::ToJson(plan);
  // The writer writes the tables' keys, no more.
  CHECK(JsonKeys(document["input"]) == SortedTableKeys<hedge::Scenario>());
  CHECK(JsonKeys(document["input"]["robots"][0]) == SortedTableKeys<hedge::Robot>());
  CHECK(JsonKeys(document["input"]["destinations"][0]) == SortedTableKeys<hedge::Destination>());
  CheckSameRecord(hedge::ReadPlanJson(document).scenario, s, "from ToJson");
  std::ostringstream text;
  hedge::WriteJson(plan, text);
  CheckSameRecord(hedge::ReadPlanJson(nlohmann::json::parse(text.str())).scenario, s,
                  "from WriteJson");
}

TEST_CASE("a plan file from before an optional field existed reads with its default") {
  hedge::Scenario s = Base();
  s.robots_may_idle = false;  // the default, which an older file means
  nlohmann::json document = hedge::ToJson(hedge::Planner().Solve(s));
  document["input"].erase("robots_may_idle");
  CHECK(hedge::ReadPlanJson(document).scenario.robots_may_idle == false);
  // A required one is refused, naming it.
  document["input"].erase("time_cost");
  CHECK_THROWS_WITH_AS(hedge::ReadPlanJson(document), "input.time_cost: missing",
                       hedge::PlanFileError);
}

TEST_CASE(
    "the scenario file's valid keys are the tables' keys, with survival beside "
    "failure_rate") {
  // Independent of the tables: docs/file-formats.md's schema, in the order the messages list it.
  CHECK(hedge::test::OnlyProblemOf(hedge::test::Edit(hedge::test::ScenarioYaml(Base()),
                                                     "{name: \"fields\"", "{nme: \"fields\""),
                                   "f") == "nme: unknown key (did you mean 'name'?)");
  const std::vector<std::string> problems =
      hedge::test::ProblemsOf(hedge::test::Edit(hedge::test::ScenarioYaml(Base()), "{name: \"r1\"",
                                                "{colour: 1, name: \"r1\""),
                              "f");
  REQUIRE(problems.size() == 1);
  CHECK(problems[0] ==
        "robots[0].colour: unknown key (valid keys: name, start, failure_rate, survival, speed)");
}

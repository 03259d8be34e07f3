// The one description of the scenario's fields: their keys (as the scenario file, the plan
// JSON's "input" and Python's to_dict spell them), whether a file must give them, and a
// one-line description. The YAML reader (src/io/scenario_yaml.cc), the JSON writer
// (src/io/json.cc), the plan reader (src/io/plan_reader.cc) and the Python conversion
// (python/src/scenario_bindings.cc: attributes, to_dict, pickling) all walk these tables, so
// they cannot drift apart.
//
// ADDING A FIELD is one edit here (after the member itself in hedge/scenario.h):
//   1. add one line to the table of its struct below, in the place its key should appear in
//      the messages that list the valid keys;
//   2. if its type is not one of std::string, double, bool, Eigen::Vector2d, std::vector<double>,
//   FailureRate
//      (or the record lists), teach the visitors its type: each has one overload per type and
//      fails to compile without one (grep "VisitValue");
//   3. its value rules (if any) go to src/model/scenario.cc's ValueProblems as before.
// A new field should be Presence::kOptional with the struct's default in plan files
// (in_plan = kOptional), so that plan files written before it still read back; the round-trip
// tests (tests/scenario_fields_test.cc, tests/python/test_api.py) then cover it unchanged.
#pragma once

#include <string_view>

#include "hedge/scenario.h"

namespace hedge::internal {

enum class Presence {
  kRequired,  // missing: "<path>: missing"
  kOptional,  // missing: the struct's default
};

struct FieldInfo {
  std::string_view key;
  // In the scenario file (YAML, Python's from_dict).
  Presence in_file = Presence::kRequired;
  // In a plan file's "input" (always written; optional for fields added after plan files were
  // first written, so that older files still read).
  Presence in_plan = Presence::kRequired;
  // A second key the scenario file accepts instead of this one ("survival" for failure_rate:
  // the YAML reader converts it), listed after this key in messages; empty if none.
  std::string_view file_alternative = {};
  // One line for Python's attribute docstring; empty for none.
  std::string_view doc = {};
};

// Calls field(info, member pointer) for each field of T, in the order of the messages that
// list valid keys. The visitor decides what to do with each type.
template <typename T>
struct Fields;

template <>
struct Fields<Robot> {
  static constexpr std::string_view kWhat = "robots";  // "must be a list of robots"
  template <typename F>
  static void Visit(F&& field) {
    field(FieldInfo{.key = "name"}, &Robot::name);
    field(FieldInfo{.key = "start"}, &Robot::start);
    field(FieldInfo{.key = "failure_rate",
                    .file_alternative = "survival",
                    .doc = "failure rate per unit time: a float, or a list of pieces "
                           "[{'until': t, 'rate': a}, ..., {'rate': a}] over absolute time"},
          &Robot::failure_rate);
    field(FieldInfo{.key = "speed", .in_file = Presence::kOptional}, &Robot::speed);
  }
};

template <>
struct Fields<Destination> {
  static constexpr std::string_view kWhat = "destinations";
  template <typename F>
  static void Visit(F&& field) {
    field(FieldInfo{.key = "name"}, &Destination::name);
    field(FieldInfo{.key = "position"}, &Destination::position);
    field(FieldInfo{.key = "reward"}, &Destination::reward);
  }
};

template <>
struct Fields<Frame> {
  static constexpr std::string_view kWhat = "frame";
  template <typename F>
  static void Visit(F&& field) {
    field(FieldInfo{.key = "type", .doc = "plane or geodetic"}, &Frame::type);
    field(FieldInfo{.key = "origin",
                    .in_file = Presence::kOptional,
                    .doc = "geodetic: [latitude, longitude] of the plane's (0, 0)"},
          &Frame::origin);
  }
};

template <>
struct Fields<Scenario> {
  template <typename F>
  static void Visit(F&& field) {
    // A file without a name takes its file name's stem (src/io/scenario_yaml.cc).
    field(FieldInfo{.key = "name", .in_file = Presence::kOptional}, &Scenario::name);
    field(
        FieldInfo{
            .key = "time_cost", .in_file = Presence::kOptional, .doc = "phi(t) = time_cost * t"},
        &Scenario::time_cost);
    field(FieldInfo{.key = "checkpoints",
                    .doc = "tau_1 < ... < tau_k (a copy: assign a new list to change them)"},
          &Scenario::checkpoints);
    field(FieldInfo{.key = "robots"}, &Scenario::robots);
    field(FieldInfo{.key = "destinations"}, &Scenario::destinations);
    field(FieldInfo{.key = "robots_may_idle",
                    .in_file = Presence::kOptional,
                    .in_plan = Presence::kOptional},
          &Scenario::robots_may_idle);
    // Positions are read and written in this frame; inside hedge they are plane points.
    field(FieldInfo{.key = "frame",
                    .in_file = Presence::kOptional,
                    .in_plan = Presence::kOptional,
                    .doc = "how positions are written (hedge/frame.h)"},
          &Scenario::frame);
  }
};

}  // namespace hedge::internal

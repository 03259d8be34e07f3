// What the scenario loaders (src/io/) need from the value rules of src/model/scenario.cc: each
// problem with the field it is about, and the helpers that word messages the same way.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "hedge/scenario.h"

namespace hedge::internal {

// A value-rule problem and the field it is about ("robots[1].speed"), so that a loader can
// drop problems on fields that hold a placeholder because the file's value could not be read.
struct Problem {
  std::string path;
  std::string message;
};

// Every value-rule problem of `scenario` (Scenario::IsValid joins their messages).
std::vector<Problem> ValueProblems(const Scenario& scenario);

// A geodetic scenario as read (positions [lat, lon]) onto the plane: each position in range is
// projected, each out of range is named ("robots[1].start = [95, 10]: latitude 95 out of
// range ..."). Nothing to do for the plane.
std::vector<Problem> ProjectToPlane(Scenario& scenario);
// The scenario with its positions as its file writes them (the inverse of ProjectToPlane).
Scenario WrittenInFrame(const Scenario& scenario);

// Their messages, one entry each (what ScenarioError lists and Scenario::IsValid joins).
std::vector<std::string> ScenarioProblems(const Scenario& scenario);

// Throws ScenarioError with every problem unless `scenario` is valid.
void ThrowIfInvalid(const Scenario& scenario);

// `text` safe for a one-line message: valid UTF-8 is kept, control characters and bytes that
// are not UTF-8 become escapes (\n, \t, \xNN).
std::string Printable(std::string_view text);

// Field paths as messages name them: Child("robots[0]", "name") is "robots[0].name",
// Index("robots", 1) is "robots[1]".
std::string Child(const std::string& path, std::string_view key);
std::string Index(std::string_view path, std::size_t i);

}  // namespace hedge::internal

// Scenario files: the YAML schema of docs/file-formats.md ("Scenario files"), loaded onto
// hedge::Scenario.
#pragma once

#include <string>
#include <string_view>

#include "hedge/scenario.h"

namespace hedge {

// Parses the YAML schema of docs/file-formats.md. `source` names the input in messages. The result
// is validated: on any problem a ScenarioError lists them all, each prefixed or named as in the
// file.
Scenario ParseScenario(std::string_view yaml_text, std::string_view source = "<string>");

// The path that names standard input (the Unix convention; "./-" is a file named "-"), and how
// messages name it.
inline constexpr std::string_view kStandardInput = "-";
inline constexpr std::string_view kStandardInputName = "<stdin>";

// Reads and parses `path` (standard input for "-"); a scenario without a `name` is named after
// the file's stem (unnamed from standard input).
Scenario LoadScenarioFile(const std::string& path);

// The scenario as a file of this schema (failure rates rather than survival, every number in
// its shortest exact form): ParseScenario reads it back to an equal scenario. Write it with
// hedge/io/atomic_file.h.
std::string ScenarioToYaml(const Scenario& scenario);

}  // namespace hedge

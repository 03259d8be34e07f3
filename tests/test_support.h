// Helpers shared by the tests: the shipped scenarios, a brute-force reference assignment, and
// one-line edits of scenario text. Written from docs/model.md, independent of the library's code.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include <doctest/doctest.h>

#include "hedge/io/scenario_file.h"
#include "hedge/scenario.h"

namespace hedge::test {

// A shipped scenario, by file name (HEDGE_SCENARIO_DIR is a compile definition of every test).
inline Scenario LoadShipped(const std::string& file) {
  return LoadScenarioFile(std::string(HEDGE_SCENARIO_DIR) + "/" + file);
}

// Every shipped scenario's file name, found at run time so that new ones are covered too.
inline std::vector<std::string> ShippedScenarios() {
  std::vector<std::string> files;
  for (const auto& entry : std::filesystem::directory_iterator(HEDGE_SCENARIO_DIR)) {
    if (entry.path().extension() == ".yaml") files.push_back(entry.path().filename().string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

// The best total of M_d - c |d - r| / v over every way to give min(n, m) robots distinct
// destinations: the plain optimal assignment with straight paths, by exhaustive search.
inline double BruteForceAssignment(const Scenario& s) {
  const int n = s.num_robots(), m = s.num_destinations();
  const int pairs = std::min(n, m);
  double best = -INFINITY;
  std::function<void(int, int, std::uint64_t, double)> search = [&](int i, int used,
                                                                   std::uint64_t taken,
                                                                   double total) {
    if (i == n) {
      if (used == pairs) best = std::max(best, total);
      return;
    }
    search(i + 1, used, taken, total);  // robot i gets nothing
    for (int d = 0; d < m; ++d) {
      if ((taken >> d) & 1u) continue;
      const double psi = s.destinations[d].reward - s.time_cost *
                                                        (s.destinations[d].position - s.robots[i].start).norm() /
                                                        s.robots[i].speed;
      search(i + 1, used + 1, taken | (std::uint64_t{1} << d), total + psi);
    }
  };
  search(0, 0, 0, 0.0);
  return best;
}

// The lines of `text`, e.g. the problems an IsValid wrote to its `why` one per line; none for "".
inline std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  for (std::size_t begin = 0; begin < text.size();) {
    std::size_t end = text.find('\n', begin);
    if (end == std::string::npos) end = text.size();
    lines.push_back(text.substr(begin, end - begin));
    begin = end + 1;
  }
  return lines;
}

// Scenario::IsValid's problems, one entry each (none when valid).
inline std::vector<std::string> ScenarioProblems(const Scenario& s) {
  std::string why;
  if (s.IsValid(&why)) return {};
  REQUIRE_MESSAGE(!why.empty(), "IsValid refused the scenario without saying why");
  return Lines(why);
}

// `text` with the first occurrence of `from` replaced by `to`.
inline std::string Edit(std::string_view text, std::string_view from, std::string_view to) {
  std::string edited(text);
  const std::size_t at = edited.find(from);
  REQUIRE_MESSAGE(at != std::string::npos, "test bug: '" << from << "' not in the text");
  edited.replace(at, from.size(), to);
  return edited;
}

// The problems ParseScenario reports for `text`; fails the test if it reports none.
inline std::vector<std::string> ProblemsOf(const std::string& text, std::string_view source) {
  try {
    ParseScenario(text, source);
  } catch (const ScenarioError& e) {
    return e.problems();
  }
  FAIL("ParseScenario accepted:\n" << text);
  return {};
}

// The single problem reported for `text`, so that tests also catch duplicated reports.
inline std::string OnlyProblemOf(const std::string& text, std::string_view source) {
  const std::vector<std::string> problems = ProblemsOf(text, source);
  REQUIRE_MESSAGE(problems.size() == 1, "problems: " << problems.size() << ", first: "
                                                     << (problems.empty() ? "" : problems[0]));
  return problems.front();
}

}  // namespace hedge::test

#include "hedge/io/failure_times.h"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <system_error>

#include <fmt/format.h>

namespace hedge {
namespace {

constexpr std::size_t kMaxProblems = 20;
constexpr double kInfinity = std::numeric_limits<double>::infinity();

std::string_view Trim(std::string_view text) {
  const auto first = text.find_first_not_of(" \t\r");
  if (first == std::string_view::npos) return {};
  const auto last = text.find_last_not_of(" \t\r");
  return text.substr(first, last - first + 1);
}

bool IsInfinityWord(std::string_view text) {
  std::string lower(text);
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return lower == "inf" || lower == "+inf" || lower == "infinity" || lower == "+infinity";
}

std::vector<std::string_view> SplitFields(std::string_view line) {
  std::vector<std::string_view> fields;
  for (std::size_t from = 0;;) {
    const std::size_t comma = line.find(',', from);
    fields.push_back(
        Trim(line.substr(from, comma == std::string_view::npos ? comma : comma - from)));
    if (comma == std::string_view::npos) return fields;
    from = comma + 1;
  }
}

// The problem with a header line, or "" (spaces and tabs are ignored).
std::string HeaderProblem(std::string_view line) {
  std::string header;
  for (char c : line) {
    if (c != ' ' && c != '\t') header += c;
  }
  if (header == "trial,robot,time") return {};
  return fmt::format("header '{}': must be 'trial,robot,time'", line);
}

struct Row {
  std::int64_t trial = -1;
  int robot = -1;
  double time = kInfinity;  // survives
};

// Reads one data line into `row`; returns the problem that refuses it, or "".
std::string ReadRow(std::string_view line, const std::map<std::string, int, std::less<>>& robots,
                    Row& row) {
  const std::vector<std::string_view> fields = SplitFields(line);
  if (fields.size() != 3) {
    return fmt::format("'{}': {} fields, expected 3 (trial,robot,time)", line, fields.size());
  }
  {
    const auto [ptr, ec] =
        std::from_chars(fields[0].data(), fields[0].data() + fields[0].size(), row.trial);
    if (ec != std::errc() || ptr != fields[0].data() + fields[0].size() || row.trial < 0) {
      return fmt::format("trial = '{}': must be a whole number >= 0", fields[0]);
    }
  }
  const auto robot = robots.find(fields[1]);
  if (robot == robots.end()) {
    return fmt::format("robot = '{}': the scenario has no robot of that name", fields[1]);
  }
  row.robot = robot->second;
  row.time = kInfinity;
  if (fields[2].empty() || IsInfinityWord(fields[2])) return {};
  const auto [ptr, ec] =
      std::from_chars(fields[2].data(), fields[2].data() + fields[2].size(), row.time);
  if (ec != std::errc() || ptr != fields[2].data() + fields[2].size()) {
    return fmt::format("time = '{}': must be a number, empty or inf (survives)", fields[2]);
  }
  // Failures happen in (0, tau_k] (docs/model.md, Failures); at 0 everyone is alive.
  if (std::isnan(row.time) || !(row.time > 0.0)) {
    return fmt::format("time = {}: must be > 0 (empty or inf: survives)", fields[2]);
  }
  return {};
}

// Per trial: each robot's time and the line that gave it (0: none yet).
using TrialRows = std::map<std::int64_t, std::vector<std::pair<double, int>>>;

// The rows as one time per trial and robot, trials numbered 0, 1, ... without gaps and every
// robot given in every trial; what is not adds to `problems`.
std::vector<std::vector<double>> TimesOf(const TrialRows& rows, const Scenario& scenario,
                                         std::string_view source,
                                         std::vector<std::string>& problems) {
  const int n = scenario.num_robots();
  std::vector<std::vector<double>> times;
  std::int64_t expected = 0;
  for (const auto& [trial, trial_rows] : rows) {
    if (trial != expected) {
      problems.push_back(fmt::format(
          "{}: trial {} is missing: trials must be numbered 0, 1, ... without gaps (next "
          "trial found: {})",
          source, expected, trial));
      break;
    }
    ++expected;
    std::vector<double>& one = times.emplace_back(n, kInfinity);
    for (int i = 0; i < n; ++i) {
      if (trial_rows[i].second == 0) {
        if (problems.size() < kMaxProblems) {
          problems.push_back(fmt::format("{}: trial {} has no row for robot {}", source, trial,
                                         scenario.robots[i].name));
        }
      } else {
        one[i] = trial_rows[i].first;
      }
    }
  }
  return times;
}

}  // namespace

FailureTimesError::FailureTimesError(std::vector<std::string> problems)
    : std::runtime_error([&] {
        std::string joined;
        for (const std::string& p : problems) joined += (joined.empty() ? "" : "\n") + p;
        return joined;
      }()),
      problems_(std::move(problems)) {}

std::vector<std::vector<double>> ParseFailureTimes(std::string_view csv, const Scenario& scenario,
                                                   std::string_view source) {
  const int n = scenario.num_robots();
  std::map<std::string, int, std::less<>> robot_index;
  for (int i = 0; i < n; ++i) robot_index.emplace(scenario.robots[i].name, i);

  std::vector<std::string> problems;
  auto problem = [&](int line, std::string message) {
    if (problems.size() < kMaxProblems) {
      problems.push_back(fmt::format("{}:{}: {}", source, line, std::move(message)));
    }
  };
  TrialRows rows;
  int line_number = 0;
  bool header_seen = false;
  std::size_t at = 0;
  while (at <= csv.size()) {
    const std::size_t end = std::min(csv.find('\n', at), csv.size());
    const std::string_view line = Trim(csv.substr(at, end - at));
    at = end + 1;
    ++line_number;
    if (line.empty()) continue;
    if (!header_seen) {
      header_seen = true;
      if (std::string bad = HeaderProblem(line); !bad.empty()) {
        problem(line_number, std::move(bad));
        break;  // the rest cannot be read column by column
      }
      continue;
    }
    Row row;
    if (std::string bad = ReadRow(line, robot_index, row); !bad.empty()) {
      problem(line_number, std::move(bad));
      continue;
    }
    auto& trial_rows = rows[row.trial];
    if (trial_rows.empty()) trial_rows.assign(n, {kInfinity, 0});
    auto& slot = trial_rows[row.robot];
    if (slot.second != 0) {
      problem(line_number, fmt::format("trial {}, robot {}: a second row (the first is line {})",
                                       row.trial, scenario.robots[row.robot].name, slot.second));
      continue;
    }
    slot = {row.time, line_number};
  }
  if (!header_seen)
    problems.push_back(fmt::format("{}: empty: expected the header 'trial,robot,time'", source));
  if (problems.empty() && rows.empty()) {
    problems.push_back(fmt::format("{}: no trials: expected rows after the header", source));
  }
  std::vector<std::vector<double>> times;
  if (problems.empty()) times = TimesOf(rows, scenario, source, problems);
  if (!problems.empty()) throw FailureTimesError(std::move(problems));
  return times;
}

std::vector<std::vector<double>> ReadFailureTimesFile(const std::string& path,
                                                      const Scenario& scenario) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw FailureTimesError({fmt::format("{}: cannot read failure times: is a directory", path)});
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    const int error = errno;
    throw FailureTimesError({fmt::format("{}: cannot read failure times: {}", path,
                                         std::generic_category().message(error))});
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad())
    throw FailureTimesError({fmt::format("{}: cannot read failure times: read error", path)});
  return ParseFailureTimes(text.str(), scenario, path);
}

std::string FailureTimesCsv(const Scenario& scenario,
                            const std::vector<std::vector<double>>& times) {
  std::string csv = "trial,robot,time\n";
  for (std::size_t t = 0; t < times.size(); ++t) {
    for (int i = 0; i < scenario.num_robots(); ++i) {
      const double time = times[t].at(i);
      csv += std::isinf(time) ? fmt::format("{},{},inf\n", t, scenario.robots[i].name)
                              : fmt::format("{},{},{:.17g}\n", t, scenario.robots[i].name, time);
    }
  }
  return csv;
}

}  // namespace hedge

// Helpers shared by the tests: the shipped scenarios, random scenarios, a one-line description
// of a scenario, a brute-force reference assignment, and one-line edits of scenario text.
// Written from docs/model.md, independent of the library's code.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <random>
#include <sstream>
#include <string>
#include <string_view>
#include <utility>
#include <type_traits>
#include <vector>

#include <Eigen/Core>
#include <doctest/doctest.h>

#include "hedge/io/scenario_file.h"
#include "hedge/policy.h"
#include "hedge/scenario.h"
#include "model/scenario_fields.h"
#include "model/scenario_rules.h"

namespace hedge::test {

// r1 finishes d1 (3 away, reward 10, c = 1) in the first interval and reports at tau_1 = 5;
// r2 (sqrt(73) away) heads for d1 too and, if r1 died before reporting, completes it at
// t = sqrt(73), reporting at tau_2 = 10: a finisher that dies before reporting leaves its
// destination open (docs/model.md, "Reward").
inline Scenario FinisherAndBackup() {
  Scenario s;
  s.name = "finisher_and_backup";
  s.checkpoints = {5.0, 10.0};
  s.robots = {{"r1", {0.0, 0.0}, 1.0, 0.1}, {"r2", {0.0, 8.0}, 1.0, 0.05}};
  s.destinations = {{"d1", {3.0, 0.0}, 10.0}};
  return s;
}

// exp(-integral of `rate` over (a, b]), written from docs/model.md ("Failure rates over time")
// without FailureRate's functions: a constant rate as exp(-lambda (b - a)), a schedule through
// its cumulative hazard Lambda(t), summed piece by piece.
inline double IntervalSurvival(const FailureRate& rate, double a, double b) {
  if (rate.pieces.size() == 1) return std::exp(-rate.pieces[0].rate * (b - a));
  const auto cumulative = [&](double t) {
    double total = 0.0, start = 0.0;
    for (const RatePiece& piece : rate.pieces) {
      if (t > start) total += piece.rate * (std::min(t, piece.until) - start);
      start = piece.until;
    }
    return total;
  };
  return std::exp(-(cumulative(b) - cumulative(a)));
}

// Every robot heads straight for d1 (destination 0) and finishes there on arrival.
inline PolicyTree HeadForD1(const Scenario& s) {
  return BuildPolicy(s, {},
                     [&](const BeliefTree& tree, const BeliefNode& node,
                         const std::vector<Eigen::Vector2d>& positions, std::vector<Move>& moves) {
                       DestinationSet taken = node.closed;
                       for (int i = 0; i < s.num_robots(); ++i) {
                         if (Contains(node.alive, i)) {
                           moves[i] = HeadFor(s, tree, node, i, positions[i], 0, &taken);
                         }
                       }
                     });
}

// The count in environment variable `name` (a study's size, e.g. HEDGE_LONE_SAMPLES), or
// `fallback` when it is unset or empty.
// Two nodes stand for the same knowledge state, reached with the same orders: the fields a
// tree built another way (in place, or below a node) must reproduce. Ids and parents are
// the callers' to compare, since a subtree built alone numbers its nodes afresh.
inline void CheckSameKnowledgeState(const BeliefNode& x, const BeliefNode& y) {
  CHECK(x.checkpoint == y.checkpoint);
  CHECK(x.probability == y.probability);
  CHECK(x.alive == y.alive);
  CHECK(x.dead == y.dead);
  CHECK(x.finished == y.finished);
  CHECK(x.finishing == y.finishing);
  CHECK(x.closed == y.closed);
  CHECK(x.kind == y.kind);
  CHECK(x.num_children == y.num_children);
}

inline int EnvironmentCount(const char* name, int fallback) {
  const char* text = std::getenv(name);
  if (text == nullptr || *text == '\0') return fallback;
  const int value = std::atoi(text);
  REQUIRE_MESSAGE(value >= 0, name << " = '" << text << "': must be a count >= 0");
  return value;
}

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

// The same, as full paths.
inline std::vector<std::filesystem::path> ShippedScenarioPaths() {
  std::vector<std::filesystem::path> paths;
  for (const std::string& file : ShippedScenarios()) {
    paths.emplace_back(std::string(HEDGE_SCENARIO_DIR) + "/" + file);
  }
  return paths;
}

// Issue 13's cases for robots_may_idle: a fast and a very slow robot.
// Thesis experiment 1 with speeds 10 (r1) and 0.1 (r2).
inline Scenario FastAndSlowThesisExp1(bool may_idle) {
  Scenario s = LoadShipped("thesis_exp1.yaml");
  s.robots[0].speed = 10.0;
  s.robots[1].speed = 0.1;
  s.robots_may_idle = may_idle;
  return s;
}
// Two destinations 10 away paying 15, nobody fails. One-to-one, the slow robot must take a task
// it reaches at t = 100 (15 - 100 = -85).
inline Scenario FastAndSlowPair(bool may_idle, std::vector<double> checkpoints) {
  Scenario s;
  s.checkpoints = std::move(checkpoints);
  s.robots = {{"fast", {0, 0}, 10.0, 0.0}, {"slow", {0, 0}, 0.1, 0.0}};
  s.destinations = {{"east", {10, 0}, 15.0}, {"west", {-10, 0}, 15.0}};
  s.robots_may_idle = may_idle;
  return s;
}

// How RandomScenario draws a mission in which no robot can reach any destination by tau_k (so
// nobody can finish before the last checkpoint). The defaults are brute_force_test's two-robot
// missions; multi_robot_search_test sets every field.
struct RandomScenarioStyle {
  // tau_k is uniform in [min_horizon, max_horizon].
  double min_horizon = 1.0;
  double max_horizon = 6.0;
  // false: the k - 1 earlier checkpoints are uniform in (0.05, 0.95) tau_k, sorted; true: tau_j
  // is j tau_k / k moved by up to 0.3 tau_k / k either way, sorted.
  bool jittered_checkpoints = false;
  // false: each robot survives the mean interval tau_k / k with a probability uniform in
  // (0.05, 0.95); true: its survival over every interval lies in [0.2, 0.95] (log-uniform rate).
  bool survival_in_every_interval = false;
  // Robots start at x uniform in [-start_half_width, start_half_width] and y uniform in
  // [start_low, start_high], raised by their own reach v tau_k when start_above_reach.
  double start_half_width = 8.0;
  double start_low = 8.0;
  double start_high = 18.0;
  bool start_above_reach = false;
  // Destinations at x uniform in [-14, 14], y in [-destination_half_height, ...height].
  double destination_half_height = 4.0;
  // Positions are redrawn until every destination is farther than margin * v tau_k from every
  // robot.
  double reach_margin = 1.02;
};

// Robots among the destinations: many are within reach before tau_k (early finishes, and pairs
// reported at different checkpoints).
inline RandomScenarioStyle WithinReachStyle() {
  RandomScenarioStyle style;
  style.min_horizon = 4.0;
  style.max_horizon = 10.0;
  style.start_low = -3.0;
  style.start_high = 5.0;
  style.reach_margin = 0.0;
  return style;
}

// A random mission "random-<serial>": n robots r1.., m destinations d1.. (rewards in [5, 25]),
// k checkpoints, c and speeds in [0.5, 2], drawn from `rng` as `style` says.
inline Scenario RandomScenario(std::mt19937& rng, int n, int m, int k, int serial,
                               const RandomScenarioStyle& style = {}) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto uniform = [&](double lo, double hi) { return lo + (hi - lo) * unit(rng); };
  Scenario s;
  s.name = "random-" + std::to_string(serial);
  s.time_cost = uniform(0.5, 2.0);
  const double last = uniform(style.min_horizon, style.max_horizon);
  std::vector<double> cuts;
  if (style.jittered_checkpoints) {
    for (int j = 1; j < k; ++j) cuts.push_back(last * (j + uniform(-0.3, 0.3)) / k);
  } else {
    for (int j = 0; j + 1 < k; ++j) cuts.push_back(uniform(0.05, 0.95) * last);
  }
  std::sort(cuts.begin(), cuts.end());
  cuts.push_back(last);
  s.checkpoints = cuts;
  // Rates: exp(-lambda dt) in [0.2, 0.95] for every interval dt, or over the mean interval.
  double lo = 0.0, hi = 0.0;
  if (style.survival_in_every_interval) {
    double shortest = INFINITY, longest = 0.0;
    for (int j = 0; j < k; ++j) {
      const double dt = cuts[j] - (j ? cuts[j - 1] : 0.0);
      shortest = std::min(shortest, dt);
      longest = std::max(longest, dt);
    }
    lo = -std::log(0.95) / shortest;
    hi = -std::log(0.2) / longest;
    REQUIRE(lo < hi);
  }
  const double mean_interval = last / k;
  for (int i = 0; i < n; ++i) {
    Robot r;
    r.name = "r" + std::to_string(i + 1);
    r.speed = uniform(0.5, 2.0);
    r.failure_rate = style.survival_in_every_interval
                         ? lo * std::pow(hi / lo, unit(rng))
                         : -std::log(uniform(0.05, 0.95)) / mean_interval;
    s.robots.push_back(r);
  }
  for (int d = 0; d < m; ++d) {
    Destination dest;
    dest.name = "d" + std::to_string(d + 1);
    dest.reward = uniform(5.0, 25.0);
    s.destinations.push_back(dest);
  }
  const double w = style.start_half_width, h = style.destination_half_height;
  for (int attempt = 0;; ++attempt) {
    REQUIRE(attempt < 100000);
    for (Robot& r : s.robots) {
      const double raise = style.start_above_reach ? r.speed * last : 0.0;
      r.start = Eigen::Vector2d(uniform(-w, w), uniform(style.start_low, style.start_high) + raise);
    }
    for (Destination& d : s.destinations) {
      d.position = Eigen::Vector2d(uniform(-14, 14), uniform(-h, h));
    }
    bool ok = true;
    for (const Robot& r : s.robots) {
      for (const Destination& d : s.destinations) {
        if ((d.position - r.start).norm() <= r.speed * last * style.reach_margin) ok = false;
      }
    }
    if (ok) break;
  }
  return s;
}

// A random mission with every robot failing at `failure_rate`: n robots r0.. starting near
// y = 30, m destinations d0.. (x in [-30, 30], y in [-10, 10], rewards in [0, 20]), checkpoints
// 1.5, 3, ..., 1.5 k, c = 0.7, speeds in [0.5, 2]. Destinations may be within reach.
inline Scenario RandomScenarioWithRate(std::mt19937& rng, int n, int m, int k,
                                       double failure_rate) {
  std::uniform_real_distribution<double> coord(-10.0, 10.0), reward(0.0, 20.0), speed(0.5, 2.0);
  Scenario s;
  s.time_cost = 0.7;
  for (int j = 1; j <= k; ++j) s.checkpoints.push_back(1.5 * j);
  for (int i = 0; i < n; ++i) {
    s.robots.push_back(
        {"r" + std::to_string(i), {coord(rng), 30.0 + coord(rng)}, speed(rng), failure_rate});
  }
  for (int d = 0; d < m; ++d) {
    s.destinations.push_back(
        {"d" + std::to_string(d), {3.0 * coord(rng), coord(rng)}, reward(rng)});
  }
  return s;
}

// Every field of `s` at full precision, on one line, for failure messages.
inline std::string Describe(const Scenario& s) {
  std::ostringstream out;
  out.precision(17);
  out << "scenario '" << s.name << "': c = " << s.time_cost << ", tau = (";
  for (std::size_t j = 0; j < s.checkpoints.size(); ++j) out << (j ? ", " : "") << s.checkpoints[j];
  out << ")";
  for (const Robot& r : s.robots) {
    out << "; robot " << r.name << " start (" << r.start.x() << ", " << r.start.y() << ") speed "
        << r.speed << " rate " << hedge::ToString(r.failure_rate);
  }
  for (const Destination& d : s.destinations) {
    out << "; dest " << d.name << " (" << d.position.x() << ", " << d.position.y() << ") reward "
        << d.reward;
  }
  return out.str();
}

// A scenario file (YAML flow style, numbers at full precision) for `s`, written from the field
// tables (src/model/scenario_fields.h) so that it holds every field, new ones too: a reported
// case can be rerun with `hedge plan`.
template <typename T>
void WriteYamlRecord(std::ostream& out, const T& record);
inline void WriteYamlValue(std::ostream& out, const std::string& value) {
  out << '"';
  for (char c : value) out << (c == '"' || c == '\\' ? "\\" : "") << c;
  out << '"';
}
inline void WriteYamlValue(std::ostream& out, double value) { out << value; }
inline void WriteYamlValue(std::ostream& out, bool value) { out << (value ? "true" : "false"); }
inline void WriteYamlValue(std::ostream& out, const Eigen::Vector2d& value) {
  out << "[" << value.x() << ", " << value.y() << "]";
}
inline void WriteYamlValue(std::ostream& out, FrameType value) { out << ToString(value); }
inline void WriteYamlValue(std::ostream& out, const FailureRate& value) {
  if (value.pieces.size() == 1 && std::isinf(value.pieces[0].until)) {
    out << value.pieces[0].rate;
    return;
  }
  out << "[";
  for (std::size_t p = 0; p < value.pieces.size(); ++p) {
    out << (p ? ", {" : "{");
    if (std::isfinite(value.pieces[p].until)) out << "until: " << value.pieces[p].until << ", ";
    out << "rate: " << value.pieces[p].rate << "}";
  }
  out << "]";
}
inline void WriteYamlValue(std::ostream& out, const Frame& value) { WriteYamlRecord(out, value); }
template <typename T>
void WriteYamlValue(std::ostream& out, const std::vector<T>& values) {
  out << "[";
  for (std::size_t i = 0; i < values.size(); ++i) {
    out << (i ? ",\n  " : "");
    if constexpr (std::is_same_v<T, double>) {
      WriteYamlValue(out, values[i]);
    } else {
      WriteYamlRecord(out, values[i]);
    }
  }
  out << "]";
}
template <typename T>
void WriteYamlRecord(std::ostream& out, const T& record) {
  const char* separator = "{";
  internal::Fields<T>::Visit([&](const internal::FieldInfo& field, auto member) {
    out << separator << field.key << ": ";
    WriteYamlValue(out, record.*member);
    separator = ", ";
  });
  out << "}";
}
inline std::string ScenarioYaml(const Scenario& s) {
  std::ostringstream out;
  out.precision(17);
  // Positions as the file writes them: [lat, lon] in a geodetic frame.
  WriteYamlRecord(out, internal::WrittenInFrame(s));
  out << "\n";
  return out.str();
}

// psi(i, d) = M_d - c |d - r_i| / v_i: what robot i earns driving straight from its start to d.
inline Eigen::MatrixXd StraightRewards(const Scenario& s) {
  Eigen::MatrixXd psi(s.num_robots(), s.num_destinations());
  for (int i = 0; i < s.num_robots(); ++i) {
    for (int d = 0; d < s.num_destinations(); ++d) {
      const Destination& dest = s.destinations[d];
      const Robot& robot = s.robots[i];
      psi(i, d) = dest.reward - s.time_cost * (dest.position - robot.start).norm() / robot.speed;
    }
  }
  return psi;
}

struct BruteForceResult {
  double total = 0.0;
  // The column given to each row, -1 for none; the first best in lexicographic order.
  std::vector<int> column_of_row;
};

// The best total of reward(row, column) over every way to pair exactly min(rows, columns) rows
// with distinct columns (rows are left out only when there are more rows than columns), by
// exhaustive search: deliberately naive, so that it shares nothing with the solver.
inline BruteForceResult BruteForceBest(const Eigen::MatrixXd& reward) {
  const int rows = static_cast<int>(reward.rows()), columns = static_cast<int>(reward.cols());
  if (rows == 0 || columns == 0) return {0.0, std::vector<int>(rows, -1)};
  BruteForceResult best{-INFINITY, std::vector<int>(rows, -1)};
  std::vector<int> column(rows, -1);
  std::vector<bool> used(columns, false);
  std::function<void(int, int, double)> search = [&](int row, int skips_left, double sum) {
    if (row == rows) {
      if (sum > best.total) best = {sum, column};
      return;
    }
    for (int c = 0; c < columns; ++c) {
      if (used[c]) continue;
      used[c] = true;
      column[row] = c;
      search(row + 1, skips_left, sum + reward(row, c));
      used[c] = false;
      column[row] = -1;
    }
    if (skips_left > 0) search(row + 1, skips_left - 1, sum);
  };
  search(0, std::max(0, rows - columns), 0.0);
  return best;
}

// The plain optimal assignment with straight paths: the best total of psi(i, d) (times
// weight[i], e.g. robot i's survival probability, when weights are given) over every way to
// give min(n, m) robots distinct destinations, by exhaustive search.
inline double BruteForceAssignment(const Scenario& s, const std::vector<double>& weight = {}) {
  Eigen::MatrixXd psi = StraightRewards(s);
  if (!weight.empty()) {
    REQUIRE(weight.size() == static_cast<std::size_t>(s.num_robots()));
    for (int i = 0; i < s.num_robots(); ++i) psi.row(i) *= weight[i];
  }
  return BruteForceBest(psi).total;
}

// Maximises by a coordinate pattern search (the independent searches' optimiser): per-coordinate
// adaptive steps (doubling on success up to 1, halving on failure) and a Hooke-Jeeves pattern
// move after every sweep; the even coordinates (radial fractions of polar waypoints) are clamped
// to [0, 1]. Stops when every step is below min_step, or after max_sweeps. The coordinates are
// swept block by block ([first, last) in `blocks`): block_value(b, q) gives, at the block's
// start, a function of q that rises with total(q) while only block b moves (total itself, or a
// cheaper share such as a subtree's value). Returns total(q) at the final q.
template <typename Total, typename BlockValue>
double PatternSearch(std::vector<double>& q, std::vector<double> step, double min_step,
                     int max_sweeps, const std::vector<std::pair<int, int>>& blocks,
                     const Total& total, const BlockValue& block_value) {
  const int n = static_cast<int>(q.size());
  auto clamp_q = [n](std::vector<double>& v) {
    for (int c = 0; c < n; c += 2) v[c] = std::clamp(v[c], 0.0, 1.0);
  };
  clamp_q(q);
  double e = total(q);
  for (int sweep = 0; sweep < max_sweeps && n > 0; ++sweep) {
    if (*std::max_element(step.begin(), step.end()) < min_step) break;
    const std::vector<double> before = q;
    for (std::size_t b = 0; b < blocks.size(); ++b) {
      const auto value = block_value(static_cast<int>(b), q);
      double v = value(q);
      for (int c = blocks[b].first; c < blocks[b].second; ++c) {
        bool moved = false;
        for (double sign : {1.0, -1.0}) {
          const double old = q[c];
          q[c] += sign * step[c];
          if (c % 2 == 0) q[c] = std::clamp(q[c], 0.0, 1.0);
          if (q[c] == old) continue;
          const double vy = value(q);
          if (vy > v) {
            v = vy;
            moved = true;
            break;
          }
          q[c] = old;
        }
        step[c] = moved ? std::min(step[c] * 2.0, 1.0) : step[c] * 0.5;
      }
    }
    e = total(q);
    std::vector<double> y(n);
    for (int c = 0; c < n; ++c) y[c] = 2.0 * q[c] - before[c];
    clamp_q(y);
    const double ey = total(y);
    if (ey > e) {
      q = std::move(y);
      e = ey;
    }
  }
  return e;
}

// The same on one objective f over all coordinates, from per-coordinate initial steps.
template <typename F>
double PatternSearch(const F& f, std::vector<double>& q, std::vector<double> step, double min_step,
                     int max_sweeps = 200000) {
  const std::vector<std::pair<int, int>> all = {{0, static_cast<int>(q.size())}};
  return PatternSearch(q, std::move(step), min_step, max_sweeps, all, f,
                       [&f](int, const std::vector<double>&) { return std::cref(f); });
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

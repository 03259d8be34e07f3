// Scenario value rules (docs/model.md "Inputs"): validation with every problem named, survival
// probabilities, and the printable-name helpers the rules and the loaders share. No file format
// here: the YAML loader is src/io/scenario_yaml.cc.
#include "hedge/scenario.h"

#include <cmath>
#include <cstddef>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "model/scenario_rules.h"

namespace hedge {
namespace internal {
namespace {

// A sanity bound on the input: the approximate method and the bound handle teams of 100
// robots and more. (The exact belief tree's bit masks hold at most 32 robots and 64
// destinations: BeliefTree checks those.)
constexpr int kMaxRobots = 10000;
constexpr int kMaxDestinations = 10000;
// Magnitude bounds that keep every derived quantity finite and meaningful (docs/robustness.md):
// with |coordinates|, |rewards|, checkpoint times, time cost and speeds at most 1e12 and speeds
// at least 1e-12, arrival times stay below 3e24 and time costs below 3e36, far from overflow,
// while real missions (coordinates of 1e6 and more) stay valid.
constexpr double kMaxMagnitude = 1e12;
constexpr double kMinSpeed = 1e-12;

std::string FormatPoint(const Eigen::Vector2d& p) { return fmt::format("[{}, {}]", p.x(), p.y()); }

// Length of the well-formed UTF-8 sequence that starts at text[at] (1 for ASCII), or 0 when
// the bytes there are not one (stray continuation byte, truncated or overlong sequence,
// surrogate, beyond U+10FFFF).
std::size_t Utf8SequenceLength(std::string_view text, std::size_t at) {
  const auto byte = [&](std::size_t i) { return static_cast<unsigned char>(text[i]); };
  const unsigned char lead = byte(at);
  if (lead < 0x80) return 1;
  std::size_t length = 0;
  char32_t code = 0, smallest = 0;
  if ((lead & 0xE0) == 0xC0) {
    length = 2, code = lead & 0x1F, smallest = 0x80;
  } else if ((lead & 0xF0) == 0xE0) {
    length = 3, code = lead & 0x0F, smallest = 0x800;
  } else if ((lead & 0xF8) == 0xF0) {
    length = 4, code = lead & 0x07, smallest = 0x10000;
  } else {
    return 0;
  }
  if (at + length > text.size()) return 0;
  for (std::size_t i = 1; i < length; ++i) {
    if ((byte(at + i) & 0xC0) != 0x80) return 0;
    code = (code << 6) | (byte(at + i) & 0x3F);
  }
  if (code < smallest || code > 0x10FFFF || (code >= 0xD800 && code <= 0xDFFF)) return 0;
  return length;
}

// C0 controls, DEL, and C1 controls (U+0080..U+009F, two bytes 0xC2 0x80..0x9F in UTF-8).
bool IsControlAt(std::string_view text, std::size_t at, std::size_t length) {
  const auto lead = static_cast<unsigned char>(text[at]);
  if (length == 1) return lead < 0x20 || lead == 0x7F;
  return length == 2 && lead == 0xC2 && static_cast<unsigned char>(text[at + 1]) < 0xA0;
}

// Names are printed in reports, JSON and SVG: they must be text.
bool IsPrintableUtf8(std::string_view text) {
  for (std::size_t at = 0; at < text.size();) {
    const std::size_t length = Utf8SequenceLength(text, at);
    if (length == 0 || IsControlAt(text, at, length)) return false;
    at += length;
  }
  return true;
}

}  // namespace

std::string Printable(std::string_view text) {
  std::string out;
  for (std::size_t at = 0; at < text.size();) {
    const std::size_t length = Utf8SequenceLength(text, at);
    if (length > 0 && !IsControlAt(text, at, length)) {
      out.append(text.substr(at, length));
      at += length;
      continue;
    }
    const std::size_t bad = length == 0 ? 1 : length;
    for (std::size_t i = 0; i < bad; ++i) {
      const char c = text[at + i];
      if (c == '\n') {
        out += "\\n";
      } else if (c == '\t') {
        out += "\\t";
      } else {
        out += fmt::format("\\x{:02x}", static_cast<unsigned char>(c));
      }
    }
    at += bad;
  }
  return out;
}

std::string Child(const std::string& path, std::string_view key) {
  return path.empty() ? std::string(key) : fmt::format("{}.{}", path, key);
}

std::string Index(std::string_view path, std::size_t i) { return fmt::format("{}[{}]", path, i); }

namespace {

// The problems found so far, and the rules shared by several fields, each adding the message
// that names the field and the value.
class ProblemList {
 public:
  std::vector<Problem> Take() { return std::move(problems_); }

  void Add(std::string path, std::string message) {
    problems_.push_back({std::move(path), std::move(message)});
  }
  // Finite first, since NaN fails every comparison and "must be finite" is the message that
  // explains it.
  void CheckPositive(const std::string& path, double value) {
    if (!std::isfinite(value)) {
      Add(path, fmt::format("{} = {}: must be finite", path, value));
    } else if (!(value > 0)) {
      Add(path, fmt::format("{} = {}: must be > 0", path, value));
    } else if (value > kMaxMagnitude) {
      Add(path, fmt::format("{} = {}: must be at most 1e12", path, value));
    }
  }
  void CheckFinite(const std::string& path, double value) {
    if (!std::isfinite(value)) {
      Add(path, fmt::format("{} = {}: must be finite", path, value));
    } else if (std::abs(value) > kMaxMagnitude) {
      Add(path, fmt::format("{} = {}: must be between -1e12 and 1e12", path, value));
    }
  }
  void CheckRate(const std::string& path, double value) {
    if (!std::isfinite(value)) {
      Add(path, fmt::format("{} = {}: must be finite", path, value));
    } else if (!(value >= 0)) {
      Add(path, fmt::format("{} = {}: must be >= 0", path, value));
    }
  }
  void CheckPoint(const std::string& path, const Eigen::Vector2d& p) {
    if (!p.allFinite()) {
      Add(path, fmt::format("{} = {}: must be finite", path, FormatPoint(p)));
    } else if (p.cwiseAbs().maxCoeff() > kMaxMagnitude) {
      Add(path,
          fmt::format("{} = {}: coordinates must be between -1e12 and 1e12", path, FormatPoint(p)));
    }
  }
  // Names identify robots and destinations in plans and reports, so they must be usable keys.
  template <typename Items>
  void CheckNames(std::string_view list, const Items& items) {
    std::map<std::string, std::size_t, std::less<>> first_index;
    for (std::size_t i = 0; i < items.size(); ++i) {
      const std::string path = Child(Index(list, i), "name");
      const std::string& name = items[i].name;
      if (name.empty()) {
        Add(path, fmt::format("{}: must not be empty", path));
        continue;
      }
      if (!IsPrintableUtf8(name)) {
        Add(path, fmt::format("{} = {:?}: must be printable UTF-8 text (no control characters)",
                              path, name));
      }
      auto [it, inserted] = first_index.emplace(name, i);
      if (!inserted) {
        Add(path, fmt::format("{} = {}: duplicate of {}", path, Printable(name),
                              Child(Index(list, it->second), "name")));
      }
    }
  }

 private:
  std::vector<Problem> problems_;
};

// Order is checked against the last finite checkpoint: a non-finite one is reported on its own
// and must not hide an ordering mistake around it.
void CheckCheckpoints(const std::vector<double>& tau, ProblemList& problems) {
  std::optional<std::size_t> last_finite;
  for (std::size_t j = 0; j < tau.size(); ++j) {
    const std::string path = Index("checkpoints", j);
    problems.CheckPositive(path, tau[j]);
    if (!std::isfinite(tau[j])) continue;
    if (last_finite && !(tau[j] > tau[*last_finite])) {
      problems.Add(path, fmt::format("{} = {}: must be greater than {} = {}", path, tau[j],
                                     Index("checkpoints", *last_finite), tau[*last_finite]));
    }
    last_finite = j;
  }
}

// A number (one piece) is named as the field itself; a schedule's pieces by their index
// (docs/model.md, "Failure rates over time").
void CheckFailureRate(const std::string& path, const FailureRate& rate, ProblemList& problems) {
  const std::vector<RatePiece>& pieces = rate.pieces;
  if (pieces.empty()) {
    problems.Add(path, fmt::format("{} = []: the schedule must not be empty (give a number, or "
                                   "pieces {{until, rate}} ending with {{rate}})",
                                   path));
    return;
  }
  if (rate.IsConstant() && !std::isfinite(pieces[0].until)) {
    problems.CheckRate(path, pieces[0].rate);
    return;
  }
  std::optional<std::size_t> last_finite;
  for (std::size_t p = 0; p < pieces.size(); ++p) {
    const std::string piece_path = Index(path, p);
    problems.CheckRate(Child(piece_path, "rate"), pieces[p].rate);
    const std::string until_path = Child(piece_path, "until");
    const double until = pieces[p].until;
    if (p + 1 == pieces.size()) {
      if (until != std::numeric_limits<double>::infinity()) {
        problems.Add(until_path, fmt::format("{} = {}: the last piece runs to the end of the "
                                             "mission and has no until (add a piece after it)",
                                             until_path, until));
      }
      continue;
    }
    problems.CheckPositive(until_path, until);
    if (!std::isfinite(until)) continue;
    if (last_finite && !(until > pieces[*last_finite].until)) {
      problems.Add(until_path, fmt::format("{} = {}: must be greater than {} = {}", until_path,
                                           until, Child(Index(path, *last_finite), "until"),
                                           pieces[*last_finite].until));
    }
    last_finite = p;
  }
}

void CheckRobots(const std::vector<Robot>& robots, ProblemList& problems) {
  if (robots.empty()) {
    problems.Add("robots", "robots: must not be empty (at least one robot is required)");
  } else if (robots.size() > static_cast<std::size_t>(kMaxRobots)) {
    problems.Add("robots", fmt::format("robots: {} robots given, at most {} are supported",
                                       robots.size(), kMaxRobots));
  }
  problems.CheckNames("robots", robots);
  for (std::size_t i = 0; i < robots.size(); ++i) {
    const Robot& robot = robots[i];
    const std::string path = Index("robots", i);
    problems.CheckPoint(Child(path, "start"), robot.start);
    problems.CheckPositive(Child(path, "speed"), robot.speed);
    if (std::isfinite(robot.speed) && robot.speed > 0 && robot.speed < kMinSpeed) {
      problems.Add(Child(path, "speed"), fmt::format("{} = {}: must be at least 1e-12",
                                                     Child(path, "speed"), robot.speed));
    }
    CheckFailureRate(Child(path, "failure_rate"), robot.failure_rate, problems);
  }
}

void CheckDestinations(const std::vector<Destination>& destinations, ProblemList& problems) {
  if (destinations.empty()) {
    problems.Add("destinations",
                 "destinations: must not be empty (at least one destination is required)");
  } else if (destinations.size() > static_cast<std::size_t>(kMaxDestinations)) {
    problems.Add("destinations",
                 fmt::format("destinations: {} destinations given, at most {} are supported",
                             destinations.size(), kMaxDestinations));
  }
  problems.CheckNames("destinations", destinations);
  for (std::size_t j = 0; j < destinations.size(); ++j) {
    const std::string path = Index("destinations", j);
    problems.CheckPoint(Child(path, "position"), destinations[j].position);
    problems.CheckFinite(Child(path, "reward"), destinations[j].reward);
  }
}

}  // namespace

std::vector<Problem> ValueProblems(const Scenario& scenario) {
  ProblemList problems;
  if (!IsPrintableUtf8(scenario.name)) {
    problems.Add("name", fmt::format("name = {:?}: must be printable UTF-8 text (no control "
                                     "characters)",
                                     scenario.name));
  }
  problems.CheckPositive("time_cost", scenario.time_cost);
  CheckCheckpoints(scenario.checkpoints, problems);
  CheckRobots(scenario.robots, problems);
  CheckDestinations(scenario.destinations, problems);
  return problems.Take();
}

std::vector<std::string> ScenarioProblems(const Scenario& scenario) {
  std::vector<std::string> messages;
  for (Problem& problem : ValueProblems(scenario)) messages.push_back(std::move(problem.message));
  return messages;
}

void ThrowIfInvalid(const Scenario& scenario) {
  if (std::vector<std::string> problems = ScenarioProblems(scenario); !problems.empty()) {
    throw ScenarioError(std::move(problems));
  }
}

}  // namespace internal

double Scenario::SurvivalProbability(int robot, int from, int to) const {
  if (robot < 0 || robot >= num_robots() || from < 0 || from > to || to > num_checkpoints()) {
    throw std::invalid_argument(
        fmt::format("SurvivalProbability(robot = {}, from = {}, to = {}): need 0 <= robot < {} and "
                    "0 <= from <= to <= {}",
                    robot, from, to, num_robots(), num_checkpoints()));
  }
  return robots[robot].failure_rate.Survival(CheckpointTime(from), CheckpointTime(to));
}

bool Scenario::IsValid(std::string* why) const {
  const std::vector<std::string> problems = internal::ScenarioProblems(*this);
  if (why != nullptr) *why = fmt::format("{}", fmt::join(problems, "\n"));
  return problems.empty();
}

ScenarioError::ScenarioError(std::vector<std::string> problems)
    : std::runtime_error(fmt::format("{}", fmt::join(problems, "\n"))),
      problems_(std::move(problems)) {}

double FailureRateFromSurvival(double probability, double time) {
  if (!(probability > 0 && probability <= 1)) {
    throw std::invalid_argument(
        fmt::format("FailureRateFromSurvival: probability = {} must be in (0, 1]", probability));
  }
  if (!(std::isfinite(time) && time > 0)) {
    throw std::invalid_argument(
        fmt::format("FailureRateFromSurvival: time = {} must be finite and > 0", time));
  }
  const double rate = -std::log(probability) / time;
  // -ln(1) is -0; a certain survivor's rate should print as 0, not -0.
  return rate == 0.0 ? 0.0 : rate;
}

}  // namespace hedge

namespace hedge::internal {

std::vector<Problem> ProjectToPlane(Scenario& scenario) {
  std::vector<Problem> problems;
  const auto project = [&](Eigen::Vector2d& position, const std::string& path) {
    std::string why;
    if (!IsValidPosition(scenario.frame, position, &why)) {
      problems.push_back({path, fmt::format("{} = {}: {}", path, FormatPoint(position), why)});
      return;
    }
    position = scenario.frame.ToPlane(position);
  };
  if (!scenario.frame.is_geodetic()) return problems;
  for (std::size_t i = 0; i < scenario.robots.size(); ++i) {
    project(scenario.robots[i].start, Child(Index("robots", i), "start"));
  }
  for (std::size_t d = 0; d < scenario.destinations.size(); ++d) {
    project(scenario.destinations[d].position, Child(Index("destinations", d), "position"));
  }
  return problems;
}

Scenario WrittenInFrame(const Scenario& scenario) {
  Scenario written = scenario;
  for (Robot& robot : written.robots) robot.start = scenario.frame.FromPlane(robot.start);
  for (Destination& d : written.destinations) d.position = scenario.frame.FromPlane(d.position);
  return written;
}

}  // namespace hedge::internal

#include "hedge/scenario.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <span>
#include <sstream>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/yaml.h>

namespace hedge {
namespace {

// Robot and destination sets are bit masks (belief_tree.h).
constexpr int kMaxRobots = 32;
constexpr int kMaxDestinations = 64;
constexpr std::size_t kMaxShownValueLength = 60;
// Magnitude bounds that keep every derived quantity finite and meaningful (README
// "Robustness"): with |coordinates|, |rewards|, checkpoint times, time cost and speeds at most
// 1e12 and speeds at least 1e-12, arrival times stay below 3e24 and time costs below 3e36, far
// from overflow, while real missions (coordinates of 1e6 and more) stay valid.
constexpr double kMaxMagnitude = 1e12;
constexpr double kMinSpeed = 1e-12;
// yaml-cpp's parser refuses deeper nesting (its DepthGuard default), so we name the limit.
constexpr int kMaxYamlDepth = 2000;

constexpr std::array<std::string_view, 5> kTopKeys = {"name", "time_cost", "checkpoints",
                                                      "robots", "destinations"};
constexpr std::array<std::string_view, 5> kRobotKeys = {"name", "start", "failure_rate",
                                                        "survival", "speed"};
constexpr std::array<std::string_view, 2> kSurvivalKeys = {"probability", "time"};
constexpr std::array<std::string_view, 3> kDestinationKeys = {"name", "position", "reward"};

// A value-rule problem and the field it is about, so that ParseScenario can drop problems on
// fields that hold a placeholder because the file's value could not be read at all.
struct Problem {
  std::string path;
  std::string message;
};

std::string Child(const std::string& path, std::string_view key) {
  return path.empty() ? std::string(key) : fmt::format("{}.{}", path, key);
}

std::string Index(std::string_view path, std::size_t i) { return fmt::format("{}[{}]", path, i); }

// True when `path` is `ancestor` or a field inside it ("robots[0].name" is inside "robots[0]").
bool IsAtOrUnder(std::string_view path, std::string_view ancestor) {
  if (!path.starts_with(ancestor)) return false;
  if (path.size() == ancestor.size()) return true;
  const char next = path[ancestor.size()];
  return next == '.' || next == '[';
}

std::string FormatPoint(const Eigen::Vector2d& p) { return fmt::format("[{}, {}]", p.x(), p.y()); }

std::string ToLower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

// Optimal string alignment distance: Levenshtein plus adjacent transpositions, the usual
// typos in a key ("sepped", "strat").
std::size_t EditDistance(std::string_view a, std::string_view b) {
  const std::size_t n = a.size(), m = b.size();
  std::vector<std::vector<std::size_t>> d(n + 1, std::vector<std::size_t>(m + 1));
  for (std::size_t i = 0; i <= n; ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= m; ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= n; ++i) {
    for (std::size_t j = 1; j <= m; ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) {
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
      }
    }
  }
  return d[n][m];
}

// The valid key `key` was most likely meant to be, if any is plausibly close: within a small
// edit distance, or a shortening of it ("rate" for "failure_rate").
std::optional<std::string_view> NearestKey(std::string_view key,
                                           std::span<const std::string_view> valid) {
  const std::string lower = ToLower(key);
  std::optional<std::string_view> best;
  std::size_t best_distance = std::numeric_limits<std::size_t>::max();
  for (std::string_view candidate : valid) {
    const std::size_t distance = EditDistance(lower, candidate);
    const bool close = distance <= std::max<std::size_t>(2, candidate.size() / 2);
    const bool contained = lower.size() >= 3 && (candidate.find(lower) != std::string_view::npos ||
                                                 lower.find(candidate) != std::string::npos);
    if ((close || contained) && distance < best_distance) {
      best = candidate;
      best_distance = distance;
    }
  }
  return best;
}

std::string JoinKeys(std::span<const std::string_view> keys) {
  return fmt::format("{}", fmt::join(keys, ", "));
}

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

// `text` safe for a one-line message: valid UTF-8 is kept, control characters and bytes that
// are not UTF-8 become escapes (\n, \t, \xNN).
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

// The node as the user wrote it, short enough for a one-line message. Quoted scalars keep
// their quotes so that `"5"` does not look like the number it is not.
std::string Describe(const YAML::Node& node) {
  std::string text;
  if (node.IsNull()) {
    text = "null";
  } else if (node.IsScalar()) {
    // fmt's debug format escapes quotes, controls and bytes that are not UTF-8 itself.
    text = node.Tag() == "!" ? fmt::format("{:?}", node.Scalar()) : Printable(node.Scalar());
  } else {
    YAML::Emitter emitter;
    emitter << YAML::Flow << node;
    text = emitter.good() ? Printable(emitter.c_str()) : std::string("<unprintable>");
  }
  if (text.size() > kMaxShownValueLength) {
    // Cut on a character boundary, never inside a UTF-8 sequence.
    std::size_t cut = kMaxShownValueLength - 3;
    while (cut > 0 && (static_cast<unsigned char>(text[cut]) & 0xC0) == 0x80) --cut;
    text = text.substr(0, cut) + "...";
  }
  return text;
}

std::vector<Problem> ValueProblems(const Scenario& scenario) {
  std::vector<Problem> problems;
  auto add = [&problems](std::string path, std::string message) {
    problems.push_back({std::move(path), std::move(message)});
  };
  // The rules shared by every number field: finite first, since NaN fails every comparison
  // and "must be finite" is the message that explains it.
  auto check_positive = [&add](const std::string& path, double value) {
    if (!std::isfinite(value)) {
      add(path, fmt::format("{} = {}: must be finite", path, value));
    } else if (!(value > 0)) {
      add(path, fmt::format("{} = {}: must be > 0", path, value));
    } else if (value > kMaxMagnitude) {
      add(path, fmt::format("{} = {}: must be at most 1e12", path, value));
    }
  };
  auto check_finite = [&add](const std::string& path, double value) {
    if (!std::isfinite(value)) {
      add(path, fmt::format("{} = {}: must be finite", path, value));
    } else if (std::abs(value) > kMaxMagnitude) {
      add(path, fmt::format("{} = {}: must be between -1e12 and 1e12", path, value));
    }
  };
  auto check_point = [&add](const std::string& path, const Eigen::Vector2d& p) {
    if (!p.allFinite()) {
      add(path, fmt::format("{} = {}: must be finite", path, FormatPoint(p)));
    } else if (p.cwiseAbs().maxCoeff() > kMaxMagnitude) {
      add(path, fmt::format("{} = {}: coordinates must be between -1e12 and 1e12", path,
                            FormatPoint(p)));
    }
  };
  // Names identify robots and destinations in plans and reports, so they must be usable keys.
  auto check_names = [&add](std::string_view list, const auto& items) {
    std::map<std::string, std::size_t, std::less<>> first_index;
    for (std::size_t i = 0; i < items.size(); ++i) {
      const std::string path = Child(Index(list, i), "name");
      const std::string& name = items[i].name;
      if (name.empty()) {
        add(path, fmt::format("{}: must not be empty", path));
        continue;
      }
      if (!IsPrintableUtf8(name)) {
        add(path, fmt::format("{} = {:?}: must be printable UTF-8 text (no control characters)",
                              path, name));
      }
      auto [it, inserted] = first_index.emplace(name, i);
      if (!inserted) {
        add(path, fmt::format("{} = {}: duplicate of {}", path, Printable(name),
                              Child(Index(list, it->second), "name")));
      }
    }
  };

  if (!IsPrintableUtf8(scenario.name)) {
    add("name", fmt::format("name = {:?}: must be printable UTF-8 text (no control characters)",
                            scenario.name));
  }
  check_positive("time_cost", scenario.time_cost);

  const std::vector<double>& tau = scenario.checkpoints;
  // Order is checked against the last finite checkpoint: a non-finite one is reported on its
  // own and must not hide an ordering mistake around it.
  std::optional<std::size_t> last_finite;
  for (std::size_t j = 0; j < tau.size(); ++j) {
    const std::string path = Index("checkpoints", j);
    check_positive(path, tau[j]);
    if (!std::isfinite(tau[j])) continue;
    if (last_finite && !(tau[j] > tau[*last_finite])) {
      add(path, fmt::format("{} = {}: must be greater than {} = {}", path, tau[j],
                            Index("checkpoints", *last_finite), tau[*last_finite]));
    }
    last_finite = j;
  }

  if (scenario.robots.empty()) {
    add("robots", "robots: must not be empty (at least one robot is required)");
  } else if (scenario.num_robots() > kMaxRobots) {
    add("robots", fmt::format("robots: {} robots given, at most {} are supported",
                              scenario.num_robots(), kMaxRobots));
  }
  check_names("robots", scenario.robots);
  for (std::size_t i = 0; i < scenario.robots.size(); ++i) {
    const Robot& robot = scenario.robots[i];
    const std::string path = Index("robots", i);
    check_point(Child(path, "start"), robot.start);
    check_positive(Child(path, "speed"), robot.speed);
    if (std::isfinite(robot.speed) && robot.speed > 0 && robot.speed < kMinSpeed) {
      add(Child(path, "speed"),
          fmt::format("{} = {}: must be at least 1e-12", Child(path, "speed"), robot.speed));
    }
    const std::string rate_path = Child(path, "failure_rate");
    if (!std::isfinite(robot.failure_rate)) {
      add(rate_path, fmt::format("{} = {}: must be finite", rate_path, robot.failure_rate));
    } else if (!(robot.failure_rate >= 0)) {
      add(rate_path, fmt::format("{} = {}: must be >= 0", rate_path, robot.failure_rate));
    }
  }

  if (scenario.destinations.empty()) {
    add("destinations", "destinations: must not be empty (at least one destination is required)");
  } else if (scenario.num_destinations() > kMaxDestinations) {
    add("destinations", fmt::format("destinations: {} destinations given, at most {} are supported",
                                    scenario.num_destinations(), kMaxDestinations));
  }
  check_names("destinations", scenario.destinations);
  for (std::size_t j = 0; j < scenario.destinations.size(); ++j) {
    const Destination& destination = scenario.destinations[j];
    const std::string path = Index("destinations", j);
    check_point(Child(path, "position"), destination.position);
    check_finite(Child(path, "reward"), destination.reward);
  }
  return problems;
}

// Maps a YAML document onto a Scenario, collecting structural problems (unknown or missing
// keys, wrong node types) instead of stopping at the first. Where a value cannot be read, the
// Scenario keeps a placeholder and the field is remembered as unusable, so that the value rules
// run afterwards do not report the same field a second time.
class Parser {
 public:
  using Fields = std::map<std::string, YAML::Node, std::less<>>;

  Scenario Parse(const YAML::Node& root, std::string default_name) {
    Scenario scenario;
    scenario.name = std::move(default_name);
    const Fields fields = KnownFields(root, "", kTopKeys);
    if (auto node = Optional(fields, "name")) {
      if (auto name = String(*node, "name")) scenario.name = *name;
    }
    if (auto node = Optional(fields, "time_cost")) {
      if (auto value = Number(*node, "time_cost")) scenario.time_cost = *value;
    }
    if (auto node = Required(fields, "", "checkpoints")) {
      scenario.checkpoints = Checkpoints(*node, "checkpoints");
    }
    if (auto node = Required(fields, "", "robots")) {
      ForEachElement(*node, "robots", "robots", [&](const YAML::Node& element, std::string path) {
        scenario.robots.push_back(ParseRobot(element, path));
      });
    }
    if (auto node = Required(fields, "", "destinations")) {
      ForEachElement(*node, "destinations", "destinations",
                     [&](const YAML::Node& element, std::string path) {
                       scenario.destinations.push_back(ParseDestination(element, path));
                     });
    }
    return scenario;
  }

  const std::vector<std::string>& problems() const { return problems_; }
  bool IsUnusable(std::string_view path) const {
    return std::any_of(unusable_.begin(), unusable_.end(),
                       [path](const std::string& u) { return IsAtOrUnder(path, u); });
  }

 private:
  void Report(std::string message) { problems_.push_back(std::move(message)); }
  void ReportValue(const std::string& path, const YAML::Node& node, std::string_view rule) {
    Report(fmt::format("{} = {}: {}", path, Describe(node), rule));
    unusable_.push_back(path);
  }

  // The entries of a map whose key is one of `valid`; every other key is reported with the
  // valid key it most likely meant.
  Fields KnownFields(const YAML::Node& map, const std::string& path,
                     std::span<const std::string_view> valid) {
    Fields fields;
    // Range-for binds each entry by value: yaml-cpp's iterator-> returns a temporary proxy.
    for (const auto& entry : map) {
      const YAML::Node& key_node = entry.first;
      if (!key_node.IsScalar()) {
        Report(fmt::format("{}: key {} must be a string", path.empty() ? "top level" : path,
                           Describe(key_node)));
        continue;
      }
      const std::string& key = key_node.Scalar();
      if (std::find(valid.begin(), valid.end(), key) == valid.end()) {
        const std::string key_path = Child(path, Printable(key));
        if (auto nearest = NearestKey(key, valid)) {
          Report(fmt::format("{}: unknown key (did you mean '{}'?)", key_path, *nearest));
        } else {
          Report(fmt::format("{}: unknown key (valid keys: {})", key_path, JoinKeys(valid)));
        }
        continue;
      }
      // yaml-cpp keeps repeated keys; YAML forbids them, and silently taking one would hide
      // an editing mistake.
      if (!fields.emplace(key, entry.second).second) {
        Report(fmt::format("{}: given more than once", Child(path, key)));
      }
    }
    return fields;
  }

  static std::optional<YAML::Node> Optional(const Fields& fields, std::string_view key) {
    auto it = fields.find(key);
    if (it == fields.end()) return std::nullopt;
    return it->second;
  }

  std::optional<YAML::Node> Required(const Fields& fields, const std::string& path,
                                     std::string_view key) {
    auto node = Optional(fields, key);
    if (!node) {
      const std::string key_path = Child(path, key);
      Report(fmt::format("{}: missing", key_path));
      unusable_.push_back(key_path);
    }
    return node;
  }

  std::optional<std::string> String(const YAML::Node& node, const std::string& path) {
    if (node.IsScalar()) return node.Scalar();
    ReportValue(path, node, "must be a string");
    return std::nullopt;
  }

  std::optional<double> Number(const YAML::Node& node, const std::string& path) {
    double value = 0.0;
    // A quoted scalar is a string in YAML even when its text is numeric.
    if (node.IsScalar() && node.Tag() != "!") {
      if (YAML::convert<double>::decode(node, value)) return value;
      // yaml-cpp refuses decimal numbers outside the range of a double: say so, rather than
      // "must be a number". Too small to represent is as good as zero.
      if (auto decimal = OutOfRangeDecimal(node.Scalar())) {
        if (std::isfinite(*decimal)) return *decimal;
        ReportValue(path, node, "must be finite (beyond the range of a double)");
        return std::nullopt;
      }
    }
    ReportValue(path, node, "must be a number");
    return std::nullopt;
  }

  // The value of `text` when it is a plain decimal number that strtod reads only with ERANGE
  // (+-inf past the largest double, 0 or subnormal below the smallest).
  static std::optional<double> OutOfRangeDecimal(const std::string& text) {
    std::size_t at = 0;
    if (at < text.size() && (text[at] == '+' || text[at] == '-')) ++at;
    const std::size_t digits_start = at;
    while (at < text.size() && std::isdigit(static_cast<unsigned char>(text[at]))) ++at;
    bool digits = at > digits_start;
    if (at < text.size() && text[at] == '.') {
      const std::size_t fraction_start = ++at;
      while (at < text.size() && std::isdigit(static_cast<unsigned char>(text[at]))) ++at;
      digits = digits || at > fraction_start;
    }
    if (!digits) return std::nullopt;
    if (at < text.size() && (text[at] == 'e' || text[at] == 'E')) {
      ++at;
      if (at < text.size() && (text[at] == '+' || text[at] == '-')) ++at;
      const std::size_t exponent_start = at;
      while (at < text.size() && std::isdigit(static_cast<unsigned char>(text[at]))) ++at;
      if (at == exponent_start) return std::nullopt;
    }
    if (at != text.size()) return std::nullopt;
    errno = 0;
    const double value = std::strtod(text.c_str(), nullptr);
    if (errno != ERANGE) return std::nullopt;
    return value;
  }

  std::optional<Eigen::Vector2d> Point(const YAML::Node& node, const std::string& path) {
    if (node.IsSequence() && node.size() == 2) {
      Eigen::Vector2d p;
      bool ok = true, beyond_range = false;
      for (int i = 0; i < 2 && ok; ++i) {
        const YAML::Node& element = node[i];
        ok = element.IsScalar() && element.Tag() != "!";
        if (!ok || YAML::convert<double>::decode(element, p[i])) continue;
        const std::optional<double> decimal = OutOfRangeDecimal(element.Scalar());
        ok = decimal.has_value();
        if (ok) p[i] = *decimal;
        beyond_range = beyond_range || (ok && !std::isfinite(*decimal));
      }
      if (ok && beyond_range) {
        ReportValue(path, node, "must be finite (beyond the range of a double)");
        return std::nullopt;
      }
      if (ok) return p;
    }
    ReportValue(path, node, "must be a list of 2 numbers");
    return std::nullopt;
  }

  std::vector<double> Checkpoints(const YAML::Node& node, const std::string& path) {
    std::vector<double> values;
    if (!node.IsSequence()) {
      ReportValue(path, node, "must be a list of numbers (use [] for none)");
      return values;
    }
    for (std::size_t j = 0; j < node.size(); ++j) {
      // NaN keeps later indices aligned with the file; the value rules skip non-finite
      // neighbours when checking the order.
      values.push_back(
          Number(node[j], Index(path, j)).value_or(std::numeric_limits<double>::quiet_NaN()));
    }
    return values;
  }

  template <typename OnElement>
  void ForEachElement(const YAML::Node& node, const std::string& path, std::string_view what,
                      OnElement on_element) {
    if (!node.IsSequence()) {
      ReportValue(path, node, fmt::format("must be a list of {}", what));
      return;
    }
    for (std::size_t i = 0; i < node.size(); ++i) on_element(node[i], Index(path, i));
  }

  Robot ParseRobot(const YAML::Node& node, const std::string& path) {
    Robot robot;
    if (!node.IsMap()) {
      ReportValue(path, node, fmt::format("must be a map with keys {}", JoinKeys(kRobotKeys)));
      return robot;
    }
    const Fields fields = KnownFields(node, path, kRobotKeys);
    if (auto n = Required(fields, path, "name")) {
      if (auto name = String(*n, Child(path, "name"))) robot.name = *name;
    }
    if (auto n = Required(fields, path, "start")) {
      if (auto start = Point(*n, Child(path, "start"))) robot.start = *start;
    }
    if (auto n = Optional(fields, "speed")) {
      if (auto speed = Number(*n, Child(path, "speed"))) robot.speed = *speed;
    }
    const std::string rate_path = Child(path, "failure_rate");
    auto rate_node = Optional(fields, "failure_rate");
    auto survival_node = Optional(fields, "survival");
    if (rate_node && survival_node) {
      Report(fmt::format("{}: give failure_rate or survival, not both", path));
    } else if (!rate_node && !survival_node) {
      Report(fmt::format("{}: missing (or give survival: {{probability: p, time: t}})", rate_path));
      unusable_.push_back(rate_path);
    }
    // Both forms are read even when both are given, so that all their problems show at once.
    std::optional<double> survival_rate;
    if (survival_node) survival_rate = SurvivalRate(*survival_node, Child(path, "survival"));
    if (rate_node) {
      if (auto rate = Number(*rate_node, rate_path)) robot.failure_rate = *rate;
    } else if (survival_node) {
      if (survival_rate) {
        robot.failure_rate = *survival_rate;
      } else {
        // The survival problem has been reported; the placeholder rate is not the user's.
        unusable_.push_back(rate_path);
      }
    }
    return robot;
  }

  // The survival form is not stored in the Scenario, so its value rules live here.
  std::optional<double> SurvivalRate(const YAML::Node& node, const std::string& path) {
    if (!node.IsMap()) {
      ReportValue(path, node, "must be a map {probability: p, time: t}");
      return std::nullopt;
    }
    const Fields fields = KnownFields(node, path, kSurvivalKeys);
    const std::string p_path = Child(path, "probability");
    const std::string t_path = Child(path, "time");
    std::optional<double> p, t;
    if (auto n = Required(fields, path, "probability")) p = Number(*n, p_path);
    if (auto n = Required(fields, path, "time")) t = Number(*n, t_path);
    if (p && !(*p > 0 && *p <= 1)) {
      Report(fmt::format("{} = {}: must be in (0, 1]", p_path, *p));
      p.reset();
    }
    if (t && !(std::isfinite(*t) && *t > 0)) {
      Report(fmt::format("{} = {}: must be finite and > 0", t_path, *t));
      t.reset();
    }
    if (!p || !t) return std::nullopt;
    const double rate = FailureRateFromSurvival(*p, *t);
    if (!std::isfinite(rate)) {
      Report(fmt::format("{} = {{probability: {}, time: {}}}: failure rate -ln(p)/t = {} is not "
                         "finite",
                         path, *p, *t, rate));
      return std::nullopt;
    }
    return rate;
  }

  Destination ParseDestination(const YAML::Node& node, const std::string& path) {
    Destination destination;
    if (!node.IsMap()) {
      ReportValue(path, node,
                  fmt::format("must be a map with keys {}", JoinKeys(kDestinationKeys)));
      return destination;
    }
    const Fields fields = KnownFields(node, path, kDestinationKeys);
    if (auto n = Required(fields, path, "name")) {
      if (auto name = String(*n, Child(path, "name"))) destination.name = *name;
    }
    if (auto n = Required(fields, path, "position")) {
      if (auto position = Point(*n, Child(path, "position"))) destination.position = *position;
    }
    if (auto n = Required(fields, path, "reward")) {
      if (auto reward = Number(*n, Child(path, "reward"))) destination.reward = *reward;
    }
    return destination;
  }

  std::vector<std::string> problems_;
  std::vector<std::string> unusable_;
};

// The line (from 1) where a second YAML document begins: content after a document marker
// ("---" or "...", at the start of a line) that follows content; none if there is one document.
// Found from the markers because yaml-cpp's LoadAll loops forever on some malformed input.
// Markers at the start of a line cannot occur inside a document (YAML 1.2, 9.1.5).
std::optional<std::size_t> SecondDocumentLine(std::string_view text) {
  auto has_content = [](std::string_view rest) {
    const std::size_t first = rest.find_first_not_of(" \t\r");
    return first != std::string_view::npos && rest[first] != '#';
  };
  bool content = false, separated = false;
  std::size_t number = 0;
  for (std::size_t at = 0; at <= text.size();) {
    const std::size_t end = std::min(text.find('\n', at), text.size());
    std::string_view line = text.substr(at, end - at);
    at = end + 1;
    ++number;
    const bool marker = (line.starts_with("---") || line.starts_with("...")) &&
                        (line.size() == 3 || line[3] == ' ' || line[3] == '\t' || line[3] == '\r');
    if (marker) {
      separated = separated || content;
      line.remove_prefix(3);
    } else if (line.starts_with('%')) {
      continue;  // a directive, before the next document's "---"
    }
    if (!has_content(line)) continue;
    if (separated) return number;
    content = true;
  }
  return std::nullopt;
}

YAML::Node LoadYaml(std::string_view yaml_text, std::string_view source) {
  try {
    // YAML::Load reads the first document only; a second one would be silently ignored (most
    // likely two files pasted together).
    if (const std::optional<std::size_t> line = SecondDocumentLine(yaml_text)) {
      throw ScenarioError({fmt::format("{}: a second YAML document starts at line {}: expected "
                                       "one scenario per file",
                                       source, *line)});
    }
    return YAML::Load(std::string(yaml_text));
  } catch (const YAML::DeepRecursion& e) {
    // Its mark is where yaml-cpp noticed, not where the nesting went too deep: not shown.
    throw ScenarioError({fmt::format("{}: malformed YAML: nested more than {} levels deep",
                                     source, kMaxYamlDepth)});
  } catch (const YAML::ParserException& e) {
    throw ScenarioError({fmt::format("{}: malformed YAML at line {}, column {}: {}", source,
                                     e.mark.line + 1, e.mark.column + 1, Printable(e.msg))});
  } catch (const YAML::Exception& e) {
    throw ScenarioError({fmt::format("{}: malformed YAML: {}", source, Printable(e.what()))});
  }
}

Scenario ParseScenarioWithDefaultName(std::string_view yaml_text, std::string_view source,
                                      std::string default_name) {
  const YAML::Node root = LoadYaml(yaml_text, source);
  if (!root.IsMap()) {
    throw ScenarioError({fmt::format("{}: the top level must be a map with keys {}, got {}",
                                     source, JoinKeys(kTopKeys),
                                     root.IsNull() ? std::string("an empty document")
                                                   : Describe(root))});
  }
  Parser parser;
  Scenario scenario;
  try {
    scenario = parser.Parse(root, std::move(default_name));
  } catch (const YAML::Exception& e) {
    // Every access above checks the node type first; this is a last guard so that a yaml-cpp
    // surprise still becomes a user-facing message rather than a crash.
    throw ScenarioError(
        {fmt::format("{}: cannot read scenario: {}", source, Printable(e.what()))});
  }
  std::vector<std::string> problems = parser.problems();
  for (Problem& problem : ValueProblems(scenario)) {
    if (!parser.IsUnusable(problem.path)) problems.push_back(std::move(problem.message));
  }
  if (!problems.empty()) throw ScenarioError(std::move(problems));
  return scenario;
}

}  // namespace

double Scenario::SurvivalProbability(int robot, int from, int to) const {
  if (robot < 0 || robot >= num_robots() || from < 0 || from > to || to > num_checkpoints()) {
    throw std::invalid_argument(fmt::format(
        "SurvivalProbability(robot = {}, from = {}, to = {}): need 0 <= robot < {} and "
        "0 <= from <= to <= {}",
        robot, from, to, num_robots(), num_checkpoints()));
  }
  return std::exp(-robots[robot].failure_rate * (CheckpointTime(to) - CheckpointTime(from)));
}

std::vector<std::string> Scenario::Validate() const {
  std::vector<std::string> messages;
  for (Problem& problem : ValueProblems(*this)) messages.push_back(std::move(problem.message));
  return messages;
}

ScenarioError::ScenarioError(std::vector<std::string> problems)
    : std::runtime_error(fmt::format("{}", fmt::join(problems, "\n"))),
      problems_(std::move(problems)) {}

Scenario ParseScenario(std::string_view yaml_text, std::string_view source) {
  return ParseScenarioWithDefaultName(yaml_text, source, "");
}

Scenario LoadScenarioFile(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw ScenarioError({fmt::format("{}: cannot read scenario file: is a directory", path)});
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    const int error = errno;
    throw ScenarioError({fmt::format("{}: cannot read scenario file: {}", path,
                                     std::generic_category().message(error))});
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) {
    throw ScenarioError({fmt::format("{}: cannot read scenario file: read error", path)});
  }
  return ParseScenarioWithDefaultName(text.str(), path,
                                      std::filesystem::path(path).stem().string());
}

double FailureRateFromSurvival(double probability, double time) {
  if (!(probability > 0 && probability <= 1)) {
    throw std::invalid_argument(fmt::format(
        "FailureRateFromSurvival: probability = {} must be in (0, 1]", probability));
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

// The scenario file's YAML schema (docs/file-formats.md, "Scenario files") mapped one-to-one onto
// Scenario, with every structural problem named; the value rules themselves are in
// src/model/scenario.cc.
#include "hedge/io/scenario_file.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <span>
#include <sstream>
#include <string>
#include <system_error>
#include <type_traits>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/yaml.h>

#include "hedge/io/names.h"
#include "model/scenario_fields.h"
#include "model/scenario_rules.h"

namespace hedge {
namespace {

using internal::Child;
using internal::Index;
using internal::Printable;
using internal::Problem;

// yaml-cpp's parser refuses deeper nesting (its DepthGuard default), so we name the limit.
constexpr int kMaxYamlDepth = 2000;
constexpr std::size_t kMaxShownValueLength = 60;

// The keys a scenario file may give for T (src/model/scenario_fields.h), in the tables' order.
template <typename T>
const std::vector<std::string_view>& FileKeys() {
  static const std::vector<std::string_view> keys = [] {
    std::vector<std::string_view> k;
    internal::Fields<T>::Visit([&](const internal::FieldInfo& field, auto) {
      k.push_back(field.key);
      if (!field.file_alternative.empty()) k.push_back(field.file_alternative);
    });
    return k;
  }();
  return keys;
}
constexpr std::array<std::string_view, 2> kSurvivalKeys = {"probability", "time"};
constexpr std::array<std::string_view, 2> kPieceKeys = {"until", "rate"};

// True when `path` is `ancestor` or a field inside it ("robots[0].name" is inside "robots[0]").
bool IsAtOrUnder(std::string_view path, std::string_view ancestor) {
  if (!path.starts_with(ancestor)) return false;
  if (path.size() == ancestor.size()) return true;
  const char next = path[ancestor.size()];
  return next == '.' || next == '[';
}

std::string JoinKeys(std::span<const std::string_view> keys) {
  return fmt::format("{}", fmt::join(keys, ", "));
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

// The value of `text` when it is a plain decimal number that strtod reads only with ERANGE
// (+-inf past the largest double, 0 or subnormal below the smallest).
std::optional<double> OutOfRangeDecimal(const std::string& text) {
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

// The problems found so far, and the fields whose values could not be read (they hold a
// placeholder, so the value rules run afterwards must not report them a second time).
class ProblemLog {
 public:
  const std::vector<std::string>& problems() const { return problems_; }
  bool IsUnusable(std::string_view path) const {
    return std::any_of(unusable_.begin(), unusable_.end(),
                       [path](const std::string& u) { return IsAtOrUnder(path, u); });
  }

 protected:
  void Report(std::string message) { problems_.push_back(std::move(message)); }
  void ReportValue(const std::string& path, const YAML::Node& node, std::string_view rule) {
    Report(fmt::format("{} = {}: {}", path, Describe(node), rule));
    unusable_.push_back(path);
  }

  std::vector<std::string> problems_;
  std::vector<std::string> unusable_;
};

// The schema's values (strings, YAML 1.2 booleans, numbers, points, number lists), each
// refused with the rule it breaks.
class ValueReader : public ProblemLog {
 protected:
  std::optional<std::string> String(const YAML::Node& node, const std::string& path) {
    if (node.IsScalar()) return node.Scalar();
    ReportValue(path, node, "must be a string");
    return std::nullopt;
  }

  // YAML 1.2's core booleans only: "yes", "on" or 1 are a YAML 1.1 habit that reads as a
  // string elsewhere, so they are refused rather than guessed.
  std::optional<bool> Bool(const YAML::Node& node, const std::string& path) {
    if (node.IsScalar() && node.Tag() != "!") {
      const std::string& text = node.Scalar();
      if (text == "true" || text == "True" || text == "TRUE") return true;
      if (text == "false" || text == "False" || text == "FALSE") return false;
    }
    ReportValue(path, node, "must be true or false");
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
};

// Maps a YAML document onto a Scenario, collecting structural problems (unknown or missing
// keys, wrong node types) instead of stopping at the first. Where a value cannot be read, the
// Scenario keeps a placeholder and the field is remembered as unusable, so that the value rules
// run afterwards do not report the same field a second time.
class Parser : public ValueReader {
 public:
  using Fields = std::map<std::string, YAML::Node, std::less<>>;

  Scenario Parse(const YAML::Node& root, std::string default_name) {
    Scenario scenario;
    scenario.name = std::move(default_name);
    ReadFields(KnownFields(root, "", FileKeys<Scenario>()), "", scenario);
    return scenario;
  }

 private:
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
        if (auto nearest = NearestName(key, valid)) {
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

  template <typename OnElement>
  void ForEachElement(const YAML::Node& node, const std::string& path, std::string_view what,
                      OnElement on_element) {
    if (!node.IsSequence()) {
      ReportValue(path, node, fmt::format("must be a list of {}", what));
      return;
    }
    for (std::size_t i = 0; i < node.size(); ++i) on_element(node[i], Index(path, i));
  }

  // Every field of `record` that the scenario file gives, as the field tables list them.
  template <typename T>
  void ReadFields(const Fields& fields, const std::string& path, T& record) {
    internal::Fields<T>::Visit([&](const internal::FieldInfo& field, auto member) {
      // The one alternative form (survival for failure_rate) gives a constant rate.
      if constexpr (std::is_same_v<std::remove_reference_t<decltype(record.*member)>,
                                   FailureRate>) {
        if (!field.file_alternative.empty()) {
          ReadRate(fields, path, record.*member);
          return;
        }
      }
      const std::optional<YAML::Node> node = field.in_file == internal::Presence::kRequired
                                                 ? Required(fields, path, field.key)
                                                 : Optional(fields, field.key);
      if (node) ReadValue(*node, Child(path, field.key), record.*member);
    });
  }

  // One reader per field type (scenario_fields.h's step 2).
  void ReadValue(const YAML::Node& node, const std::string& path, std::string& value) {
    if (auto read = String(node, path)) value = *read;
  }
  void ReadValue(const YAML::Node& node, const std::string& path, double& value) {
    if (auto read = Number(node, path)) value = *read;
  }
  void ReadValue(const YAML::Node& node, const std::string& path, FailureRate& value) {
    if (node.IsSequence()) {
      value = RateSchedule(node, path);
    } else if (node.IsMap()) {
      ReportValue(path, node,
                  "must be a number or a list of pieces [{until: t, rate: a}, ..., {rate: a}]");
    } else if (auto rate = Number(node, path)) {
      value = *rate;
    }
  }
  void ReadValue(const YAML::Node& node, const std::string& path, bool& value) {
    if (auto read = Bool(node, path)) value = *read;
  }
  void ReadValue(const YAML::Node& node, const std::string& path, Eigen::Vector2d& value) {
    if (auto read = Point(node, path)) value = *read;
  }
  void ReadValue(const YAML::Node& node, const std::string& path, std::vector<double>& value) {
    value = Checkpoints(node, path);
  }
  void ReadValue(const YAML::Node& node, const std::string& path, FrameType& value) {
    if (auto read = String(node, path)) {
      try {
        value = ParseFrameType(*read);
      } catch (const std::invalid_argument&) {
        ReportValue(path, node, "must be plane or geodetic");
      }
    }
  }
  void ReadValue(const YAML::Node& node, const std::string& path, Frame& value) {
    value = ParseRecord<Frame>(node, path);
  }
  template <typename T>
  void ReadValue(const YAML::Node& node, const std::string& path, std::vector<T>& records) {
    ForEachElement(node, path, internal::Fields<T>::kWhat,
                   [&](const YAML::Node& element, std::string element_path) {
                     records.push_back(ParseRecord<T>(element, element_path));
                   });
  }

  template <typename T>
  T ParseRecord(const YAML::Node& node, const std::string& path) {
    T record;
    if (!node.IsMap()) {
      ReportValue(path, node, fmt::format("must be a map with keys {}", JoinKeys(FileKeys<T>())));
      return record;
    }
    ReadFields(KnownFields(node, path, FileKeys<T>()), path, record);
    return record;
  }

  // A robot's failure_rate, given as such (a number or a schedule) or as survival:
  // {probability, time} (a constant rate).
  void ReadRate(const Fields& fields, const std::string& path, FailureRate& failure_rate) {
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
      ReadValue(*rate_node, rate_path, failure_rate);
    } else if (survival_node) {
      if (survival_rate) {
        failure_rate = *survival_rate;
      } else {
        // The survival problem has been reported; the placeholder rate is not the user's.
        unusable_.push_back(rate_path);
      }
    }
  }

  // [{until: t_1, rate: a_1}, ..., {rate: a_last}] (docs/file-formats.md, "Failure rates over
  // time"); the order and value rules are the Scenario's (src/model/scenario.cc).
  FailureRate RateSchedule(const YAML::Node& node, const std::string& path) {
    FailureRate schedule{std::vector<RatePiece>{}};
    for (std::size_t p = 0; p < node.size(); ++p) {
      const std::string piece_path = Index(path, p);
      RatePiece& piece = schedule.pieces.emplace_back();
      const YAML::Node& element = node[p];
      if (!element.IsMap()) {
        ReportValue(piece_path, element,
                    p + 1 == node.size() ? "must be a map {rate: a} (the last piece)"
                                         : "must be a map {until: t, rate: a}");
        continue;
      }
      const Fields fields = KnownFields(element, piece_path, kPieceKeys);
      if (auto n = Required(fields, piece_path, "rate")) {
        if (auto rate = Number(*n, Child(piece_path, "rate"))) piece.rate = *rate;
      }
      const std::string until_path = Child(piece_path, "until");
      if (auto n = Optional(fields, "until")) {
        if (auto until = Number(*n, until_path)) piece.until = *until;
      } else if (p + 1 < node.size()) {
        Report(fmt::format("{}: missing (only the last piece runs to the end of the mission)",
                           until_path));
        unusable_.push_back(until_path);
      }
    }
    return schedule;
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
      Report(
          fmt::format("{} = {{probability: {}, time: {}}}: failure rate -ln(p)/t = {} is not "
                      "finite",
                      path, *p, *t, rate));
      return std::nullopt;
    }
    return rate;
  }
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
      throw ScenarioError(
          {fmt::format("{}: a second YAML document starts at line {}: expected "
                       "one scenario per file",
                       source, *line)});
    }
    return YAML::Load(std::string(yaml_text));
  } catch (const YAML::DeepRecursion& e) {
    // Its mark is where yaml-cpp noticed, not where the nesting went too deep: not shown.
    throw ScenarioError({fmt::format("{}: malformed YAML: nested more than {} levels deep", source,
                                     kMaxYamlDepth)});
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
    throw ScenarioError(
        {fmt::format("{}: the top level must be a map with keys {}, got {}", source,
                     JoinKeys(FileKeys<Scenario>()),
                     root.IsNull() ? std::string("an empty document") : Describe(root))});
  }
  // A saved plan (hedge plan --json) is YAML too, and would get an "unknown key" per member.
  if (root["input"] && root["nodes"] && root["expected_reward"]) {
    throw ScenarioError({fmt::format(
        "{}: this is a plan (hedge plan --json), not a scenario: use --plan {} (hedge simulate, "
        "compare, render), hedge export {}, or plan its scenario again",
        source, source, source)});
  }
  Parser parser;
  Scenario scenario;
  try {
    scenario = parser.Parse(root, std::move(default_name));
  } catch (const YAML::Exception& e) {
    // Every access above checks the node type first; this is a last guard so that a yaml-cpp
    // surprise still becomes a user-facing message rather than a crash.
    throw ScenarioError({fmt::format("{}: cannot read scenario: {}", source, Printable(e.what()))});
  }
  std::vector<std::string> problems = parser.problems();
  // Geodetic positions: in range, then onto the plane the value rules and the planner use.
  if (std::string why; !scenario.frame.IsValid(&why)) {
    problems.push_back(why);
  } else if (scenario.frame.is_geodetic()) {
    for (Problem& problem : internal::ProjectToPlane(scenario)) {
      problems.push_back(std::move(problem.message));
    }
  }
  for (Problem& problem : internal::ValueProblems(scenario)) {
    if (!parser.IsUnusable(problem.path)) problems.push_back(std::move(problem.message));
  }
  if (!problems.empty()) throw ScenarioError(std::move(problems));
  return scenario;
}

}  // namespace

Scenario ParseScenario(std::string_view yaml_text, std::string_view source) {
  return ParseScenarioWithDefaultName(yaml_text, source, "");
}

Scenario LoadScenarioFile(const std::string& path) {
  if (path == kStandardInput) {
    std::ostringstream text;
    text << std::cin.rdbuf();
    if (std::cin.bad()) {
      throw ScenarioError(
          {fmt::format("{}: cannot read scenario: read error", kStandardInputName)});
    }
    return ParseScenarioWithDefaultName(text.str(), kStandardInputName, "");
  }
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

namespace {

// Values as YAML flow text: names as JSON strings (a JSON string is a YAML double-quoted
// scalar), numbers in their shortest exact form, so that the reader gets the same doubles.
std::string YamlValue(const std::string& value) { return nlohmann::json(value).dump(); }
std::string YamlValue(double value) { return fmt::format("{}", value); }
std::string YamlValue(bool value) { return value ? "true" : "false"; }
std::string YamlValue(const Eigen::Vector2d& value) {
  return fmt::format("[{}, {}]", value.x(), value.y());
}
std::string YamlValue(const std::vector<double>& values) {
  std::string out = "[";
  for (std::size_t i = 0; i < values.size(); ++i) out += (i > 0 ? ", " : "") + YamlValue(values[i]);
  return out + "]";
}
std::string YamlValue(FrameType value) { return std::string(ToString(value)); }
// A number for a constant rate, else the schedule as a flow list of pieces.
std::string YamlValue(const FailureRate& value) {
  if (value.IsConstant() && std::isinf(value.pieces[0].until))
    return YamlValue(value.pieces[0].rate);
  std::string out = "[";
  for (std::size_t p = 0; p < value.pieces.size(); ++p) {
    const RatePiece& piece = value.pieces[p];
    out += p > 0 ? ", {" : "{";
    if (std::isfinite(piece.until)) out += "until: " + YamlValue(piece.until) + ", ";
    out += "rate: " + YamlValue(piece.rate) + "}";
  }
  return out + "]";
}
// A robot or destination on one line: {name: "r1", start: [0, 10], ...}.
template <typename T>
std::string YamlRecord(const T& record) {
  std::string out;
  internal::Fields<T>::Visit([&](const internal::FieldInfo& field, auto member) {
    out += fmt::format("{}{}: {}", out.empty() ? "{" : ", ", field.key, YamlValue(record.*member));
  });
  return out + "}";
}
std::string YamlValue(const Frame& value) { return YamlRecord(value); }
// The lists of records as block sequences, one record a line.
template <typename T>
std::string YamlValue(const std::vector<T>& records) {
  std::string out;
  for (const T& record : records) out += "\n  - " + YamlRecord(record);
  return out;
}

}  // namespace

std::string ScenarioToYaml(const Scenario& scenario) {
  // The fields of src/model/scenario_fields.h, in its order.
  // Positions as the file writes them ([lat, lon] in a geodetic frame; through degrees and
  // back they move by nanometres).
  const Scenario written = internal::WrittenInFrame(scenario);
  std::string out;
  internal::Fields<Scenario>::Visit([&](const internal::FieldInfo& field, auto member) {
    const std::string value = YamlValue(written.*member);
    out += fmt::format("{}:{}{}\n", field.key, value.starts_with('\n') ? "" : " ", value);
  });
  return out;
}

}  // namespace hedge

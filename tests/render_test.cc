// Figures: every figure type for every shipped scenario, in every format, checked as a reader's
// tools would check them (SVG parses as XML, PNG has the requested size and is not blank), and
// the sweep that shows the thesis' Figure 13 jump.
#include "hedge/render/render.h"
#include "hedge/render/schedule_figure.h"
#include "hedge/schedule.h"

#include <cairo.h>
#include <fmt/format.h>
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <numbers>
#include <random>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "analysis/preference_region.h"
#include "hedge/baselines.h"
#include "hedge/evaluate.h"
#include "hedge/io/scenario_file.h"
#include "render/canvas.h"
#include "render/figures.h"
#include "render/layout.h"
#include "hedge/planner.h"
#include "hedge/sweep.h"
#include "test_support.h"

#ifndef HEDGE_SCENARIO_DIR
#define HEDGE_SCENARIO_DIR "scenarios"
#endif

namespace {

namespace fs = std::filesystem;

using hedge::test::ShippedScenarioPaths;

// Figures need a plan, not the best one: a single start keeps the larger scenarios quick.
hedge::Planner::Options QuickPlanner() {
  hedge::Planner::Options options;
  options.max_starts = 1;
  options.max_alternations = 5;
  options.max_lbfgs_iterations = 100;
  return options;
}

// A schedule search small enough for a figure test: its numbers are not under test here.
hedge::ScheduleOptimizer::Options QuickSchedule() {
  hedge::ScheduleOptimizer::Options search;
  search.scan_points = 40;
  search.grid_points = 6;
  search.num_threads = 2;
  search.planner = QuickPlanner();
  return search;
}

const hedge::Plan& PlanFor(const fs::path& path) {
  static std::map<fs::path, hedge::Plan> plans;
  auto it = plans.find(path);
  if (it == plans.end()) {
    it = plans
             .emplace(path,
                      hedge::Planner(QuickPlanner()).Solve(hedge::LoadScenarioFile(path.string())))
             .first;
  }
  return it->second;
}

// `file`'s mission with `k` evenly spaced checkpoints ending at its last one.
hedge::Scenario WithCheckpoints(std::string_view file, int k) {
  hedge::Scenario scenario =
      hedge::LoadScenarioFile((fs::path(HEDGE_SCENARIO_DIR) / file).string());
  const double last = scenario.checkpoints.back();
  scenario.checkpoints.clear();
  for (int j = 1; j <= k; ++j) scenario.checkpoints.push_back(last * j / k);
  return scenario;
}

// A plan of `scenario` under a baseline, as the figure would draw it: large trees are drawn
// the same way whoever chose the waypoints, and the baseline needs no search.
hedge::Plan BaselinePlan(const hedge::Scenario& scenario) {
  hedge::PolicyTree chosen = hedge::ReactivePolicy(scenario);
  hedge::Plan plan;
  plan.scenario = scenario;
  plan.evaluation = hedge::Evaluate(scenario, chosen.tree, chosen.policy);
  plan.tree = std::move(chosen.tree);
  plan.policy = std::move(chosen.policy);
  return plan;
}

hedge::Plan ThesisPlan(std::string_view file) {
  return hedge::Planner().Solve(
      hedge::LoadScenarioFile((fs::path(HEDGE_SCENARIO_DIR) / file).string()));
}

// A minimal XML well-formedness check: balanced, properly nested tags with quoted attributes,
// one root element, entities well formed. Returns an empty string when well formed, else what
// is wrong and where.
std::string XmlProblem(std::string_view xml) {
  std::vector<std::string> open;
  int roots = 0;
  std::size_t i = 0;
  auto is_name_char = [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == ':' || c == '-' ||
           c == '.';
  };
  auto where = [&](std::string_view what) {
    return std::string(what) + " at " + std::to_string(i);
  };
  while (i < xml.size()) {
    if (xml[i] != '<') {
      if (xml[i] == '&') {
        const std::size_t semi = xml.find(';', i);
        if (semi == std::string_view::npos || semi - i > 10) return where("bad entity");
      } else if (open.empty() && !std::isspace(static_cast<unsigned char>(xml[i]))) {
        return where("text outside the root element");
      }
      ++i;
      continue;
    }
    if (xml.substr(i, 4) == "<!--") {
      const std::size_t end = xml.find("-->", i);
      if (end == std::string_view::npos) return where("unterminated comment");
      i = end + 3;
    } else if (xml.substr(i, 2) == "<?") {
      const std::size_t end = xml.find("?>", i);
      if (end == std::string_view::npos) return where("unterminated declaration");
      i = end + 2;
    } else if (xml.substr(i, 9) == "<![CDATA[") {
      const std::size_t end = xml.find("]]>", i);
      if (end == std::string_view::npos) return where("unterminated CDATA");
      i = end + 3;
    } else if (xml.substr(i, 2) == "<!") {
      const std::size_t end = xml.find('>', i);
      if (end == std::string_view::npos) return where("unterminated declaration");
      i = end + 1;
    } else if (xml.substr(i, 2) == "</") {
      std::size_t j = i + 2;
      while (j < xml.size() && is_name_char(xml[j])) ++j;
      const std::string name(xml.substr(i + 2, j - i - 2));
      while (j < xml.size() && std::isspace(static_cast<unsigned char>(xml[j]))) ++j;
      if (j >= xml.size() || xml[j] != '>') return where("bad end tag");
      if (open.empty() || open.back() != name)
        return where("end tag </" + name + "> does not match");
      open.pop_back();
      i = j + 1;
    } else {
      std::size_t j = i + 1;
      while (j < xml.size() && is_name_char(xml[j])) ++j;
      const std::string name(xml.substr(i + 1, j - i - 1));
      if (name.empty()) return where("bad start tag");
      bool self_closing = false;
      while (true) {
        while (j < xml.size() && std::isspace(static_cast<unsigned char>(xml[j]))) ++j;
        if (j >= xml.size()) return where("unterminated tag <" + name + ">");
        if (xml[j] == '>') {
          ++j;
          break;
        }
        if (xml.substr(j, 2) == "/>") {
          self_closing = true;
          j += 2;
          break;
        }
        const std::size_t attribute = j;
        while (j < xml.size() && is_name_char(xml[j])) ++j;
        if (j == attribute || j >= xml.size() || xml[j] != '=')
          return where("bad attribute in <" + name + ">");
        ++j;
        if (j >= xml.size() || (xml[j] != '"' && xml[j] != '\''))
          return where("unquoted attribute");
        const std::size_t close = xml.find(xml[j], j + 1);
        if (close == std::string_view::npos) return where("unterminated attribute");
        if (xml.substr(j + 1, close - j - 1).find('<') != std::string_view::npos) {
          return where("'<' in an attribute");
        }
        j = close + 1;
      }
      if (open.empty()) ++roots;
      if (!self_closing) open.push_back(name);
      i = j;
    }
  }
  if (!open.empty()) return "unclosed <" + open.back() + ">";
  if (roots != 1) return "expected one root element, found " + std::to_string(roots);
  return "";
}

int Occurrences(std::string_view text, std::string_view what) {
  int count = 0;
  for (std::size_t at = text.find(what); at != std::string_view::npos;
       at = text.find(what, at + 1)) {
    ++count;
  }
  return count;
}

int ExpectedWaypointSegments(const hedge::Plan& plan) {
  int segments = 0;
  for (int id : plan.tree.decision_nodes()) segments += hedge::Count(plan.tree.node(id).alive);
  return segments;
}

struct PngInfo {
  int width = 0;
  int height = 0;
  double luminance_variance = 0.0;
  double non_white_fraction = 0.0;
};

// Reads the size from the IHDR chunk, then decodes with Cairo to look at the pixels.
PngInfo InspectPng(const std::string& bytes) {
  PngInfo info;
  REQUIRE(bytes.size() > 33);
  REQUIRE(bytes.substr(0, 8) == std::string("\x89PNG\r\n\x1a\n", 8));
  REQUIRE(bytes.substr(12, 4) == "IHDR");
  auto be32 = [&](std::size_t at) {
    return (static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[at])) << 24) |
           (static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[at + 1])) << 16) |
           (static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[at + 2])) << 8) |
           static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[at + 3]));
  };
  info.width = static_cast<int>(be32(16));
  info.height = static_cast<int>(be32(20));

  struct Reader {
    const std::string* bytes;
    std::size_t at = 0;
  } reader{&bytes};
  cairo_surface_t* image = cairo_image_surface_create_from_png_stream(
      [](void* closure, unsigned char* data, unsigned int length) {
        auto* r = static_cast<Reader*>(closure);
        if (r->at + length > r->bytes->size()) return CAIRO_STATUS_READ_ERROR;
        std::copy_n(r->bytes->data() + r->at, length, data);
        r->at += length;
        return CAIRO_STATUS_SUCCESS;
      },
      &reader);
  REQUIRE(cairo_surface_status(image) == CAIRO_STATUS_SUCCESS);
  CHECK(cairo_image_surface_get_width(image) == info.width);
  CHECK(cairo_image_surface_get_height(image) == info.height);
  cairo_surface_flush(image);
  const unsigned char* data = cairo_image_surface_get_data(image);
  const int stride = cairo_image_surface_get_stride(image);
  double sum = 0.0;
  double sum_sq = 0.0;
  std::int64_t non_white = 0;
  for (int y = 0; y < info.height; ++y) {
    const auto* row = reinterpret_cast<const std::uint32_t*>(data + y * stride);
    for (int x = 0; x < info.width; ++x) {
      const std::uint32_t p = row[x];
      const double l = 0.299 * ((p >> 16) & 0xff) + 0.587 * ((p >> 8) & 0xff) + 0.114 * (p & 0xff);
      sum += l;
      sum_sq += l * l;
      if (l < 250) ++non_white;
    }
  }
  const double n = static_cast<double>(info.width) * info.height;
  info.luminance_variance = sum_sq / n - (sum / n) * (sum / n);
  info.non_white_fraction = static_cast<double>(non_white) / n;
  cairo_surface_destroy(image);
  return info;
}

// A running average that wanders around `exact` and settles, like a Monte Carlo run.
hedge::ConvergenceSeries SyntheticSeries(const std::string& label, double exact, unsigned seed) {
  hedge::ConvergenceSeries series;
  series.label = label;
  series.exact = exact;
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(exact, 5.0);
  double sum = 0.0;
  for (std::int64_t n = 1; n <= 20000; ++n) {
    sum += noise(rng);
    series.points.emplace_back(n, sum / n);
  }
  return series;
}

// `hedge compare` on experiment 1 as the convergence figure gets it: its 11 policies, the 5
// that share seed 2 identical (one curve, one entry).
std::vector<hedge::ConvergenceSeries> CompareSeries() {
  std::vector<hedge::ConvergenceSeries> compare;
  const char* names[] = {
      "plan",           "reactive",     "fixed",           "toward:r1=d1",    "toward:r1=d2",
      "toward:r2=d1",   "toward:r2=d2", "committed:r1=d1", "committed:r1=d2", "committed:r2=d1",
      "committed:r2=d2"};
  const unsigned seeds[] = {1, 2, 2, 2, 3, 4, 5, 2, 6, 7, 2};
  for (int k = 0; k < 11; ++k) {
    compare.push_back(SyntheticSeries(names[k], -2.0 + 0.5 * seeds[k], seeds[k]));
  }
  return compare;
}

hedge::SweepSpec QuickSweep(const hedge::Scenario& scenario) {
  hedge::SweepSpec spec;
  spec.parameter = hedge::SweepParameter::kSurvival;
  spec.target = scenario.robots.back().name;
  spec.range = {0.0, 1.0, 2};
  spec.jump_bisections = 0;
  return spec;
}

bool CanSweepSurvival(const hedge::Scenario& scenario) {
  return scenario.num_robots() >= 2 && scenario.num_checkpoints() >= 1;
}

// Files in `dir` (hidden ones too), to check that failures leave nothing behind.
std::vector<std::string> Listing(const fs::path& dir) {
  std::vector<std::string> names;
  for (const fs::directory_entry& entry : fs::directory_iterator(dir)) {
    names.push_back(entry.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

struct TemporaryDirectory {
  fs::path path;
  TemporaryDirectory() {
    path =
        fs::temp_directory_path() / ("hedge_render_test_" + std::to_string(std::random_device{}()));
    fs::create_directories(path);
  }
  ~TemporaryDirectory() {
    std::error_code ignored;
    fs::remove_all(path, ignored);
  }
};

// A figure size in points and its font scale, as the paper recipes use them.
struct FigureSize {
  int width, height;
  double font_scale;
};

// `plan` drawn as RenderPlan draws it at `size` (no title), on a canvas that records whatever
// leaves it; *drawn gets the positions the renderer used.
std::unique_ptr<hedge::internal::Canvas> DrawRecorded(
    const hedge::Plan& plan, const FigureSize& size, hedge::internal::PlanLabels* drawn,
    hedge::RenderOptions::PlanLayout layout = hedge::RenderOptions::PlanLayout::kAuto) {
  hedge::RenderOptions options;
  options.layout = layout;
  options.width = size.width;
  options.height = size.height;
  options.font_scale = size.font_scale;
  options.title = "";
  auto canvas = hedge::internal::Canvas::Recording(size.width, size.height);
  canvas->Scale(size.font_scale);
  hedge::internal::DrawPlanFigure(*canvas, plan, options, drawn);
  return canvas;
}

}  // namespace

TEST_CASE("ImageFormatFromPath: the extension picks the format, case-insensitively") {
  CHECK(hedge::ImageFormatFromPath("plan.svg") == hedge::ImageFormat::kSvg);
  CHECK(hedge::ImageFormatFromPath("out/plan.PNG") == hedge::ImageFormat::kPng);
  CHECK(hedge::ImageFormatFromPath("a.b/plan.pdf") == hedge::ImageFormat::kPdf);
  CHECK_THROWS_WITH_AS(hedge::ImageFormatFromPath("plan.jpg"),
                       doctest::Contains("unknown image extension '.jpg'"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(hedge::ImageFormatFromPath("plan"), doctest::Contains("no extension"),
                       std::invalid_argument);
  for (hedge::ImageFormat format :
       {hedge::ImageFormat::kSvg, hedge::ImageFormat::kPng, hedge::ImageFormat::kPdf}) {
    CHECK(hedge::ParseImageFormat(hedge::ToString(format)) == format);
  }
  CHECK_THROWS_WITH_AS(hedge::ParseImageFormat("gif"), doctest::Contains("'gif'"),
                       std::invalid_argument);
}

TEST_CASE("RenderOptions: defaults are valid; sizes too small to read are not") {
  std::string why;
  CHECK(hedge::RenderOptions{}.IsValid(&why));
  hedge::RenderOptions options;
  options.width = 100;
  CHECK_FALSE(options.IsValid(&why));
  CHECK(why.find("width = 100") != std::string::npos);
  CHECK_THROWS_WITH_AS(
      hedge::RenderPlanToString(ThesisPlan("thesis_exp1.yaml"), options, hedge::ImageFormat::kSvg),
      doctest::Contains("width = 100"), std::invalid_argument);
}

TEST_CASE(
    "RenderPlan: every shipped scenario gives well-formed SVG with one waypoint path per "
    "decision node and robot") {
  for (const fs::path& path : ShippedScenarioPaths()) {
    CAPTURE(path);
    const hedge::Plan& plan = PlanFor(path);
    const std::string svg = hedge::RenderPlanToString(plan, {}, hedge::ImageFormat::kSvg);
    CHECK(svg.rfind("<?xml", 0) == 0);
    CHECK(XmlProblem(svg) == "");
    // Each waypoint segment is its own <path>, the only strokes with a bevel join.
    CHECK(Occurrences(svg, "stroke-linejoin:bevel") == ExpectedWaypointSegments(plan));
    CHECK(Occurrences(svg, "<path") > ExpectedWaypointSegments(plan));
  }
}

TEST_CASE(
    "RenderPlan: every shipped scenario gives a PNG of the requested size that is not "
    "blank, and a PDF") {
  for (const fs::path& path : ShippedScenarioPaths()) {
    CAPTURE(path);
    const hedge::Plan& plan = PlanFor(path);
    const PngInfo png = InspectPng(hedge::RenderPlanToString(plan, {}, hedge::ImageFormat::kPng));
    CHECK(png.width == 900);
    CHECK(png.height == 700);
    CHECK(png.luminance_variance > 100.0);
    CHECK(png.non_white_fraction > 0.05);
    const std::string pdf = hedge::RenderPlanToString(plan, {}, hedge::ImageFormat::kPdf);
    CHECK(pdf.rfind("%PDF-", 0) == 0);
    CHECK(pdf.find("%%EOF") != std::string::npos);
  }
  hedge::RenderOptions small;
  small.width = 640;
  small.height = 480;
  const PngInfo png = InspectPng(
      hedge::RenderPlanToString(ThesisPlan("thesis_fig14.yaml"), small, hedge::ImageFormat::kPng));
  CHECK(png.width == 640);
  CHECK(png.height == 480);
  CHECK(png.luminance_variance > 100.0);
}

TEST_CASE("RenderPlan: the thesis' completion percentages are written on the routes") {
  // Experiment 1 (Figure 5): r1 goes to d2 when r2 dies and it lives, 25.0%; r2 reaches d2
  // 50.0% of the time whoever else lives (its two outcomes share one arrow).
  const std::string exp1 =
      hedge::RenderPlanToString(ThesisPlan("thesis_exp1.yaml"), {}, hedge::ImageFormat::kSvg);
  const std::string exp1_pdf =
      hedge::RenderPlanToString(ThesisPlan("thesis_exp1.yaml"), {}, hedge::ImageFormat::kPdf);
  // Cairo draws text as glyphs in SVG, so count the dashed route arrows instead: one per
  // distinct (robot, start, destination), three in experiment 1, plus the legend's sample.
  CHECK(Occurrences(exp1, "stroke-dasharray:6,4") == 3 + 1);
  CHECK(!exp1_pdf.empty());
  // Experiment 3 (Figure 9): five distinct routes (r1 to d2 from P0 and P1, r1 to d1 from P1,
  // r2 to d2 from P0 and P1).
  const std::string exp3 =
      hedge::RenderPlanToString(ThesisPlan("thesis_exp3.yaml"), {}, hedge::ImageFormat::kSvg);
  CHECK(Occurrences(exp3, "stroke-dasharray:6,4") == 5 + 1);
}

TEST_CASE("RenderPlan: unknown extension and unwritable path throw and leave no file") {
  const hedge::Plan plan = ThesisPlan("thesis_exp1.yaml");
  TemporaryDirectory tmp;
  CHECK_THROWS_WITH_AS(hedge::RenderPlan(plan, {}, (tmp.path / "plan.jpg").string()),
                       doctest::Contains("'.jpg'"), std::invalid_argument);
  CHECK(Listing(tmp.path).empty());
  CHECK_THROWS_WITH_AS(hedge::RenderPlan(plan, {}, (tmp.path / "missing" / "plan.svg").string()),
                       doctest::Contains("cannot write"), std::runtime_error);
  CHECK(Listing(tmp.path).empty());
  // The target is a directory: the rename fails, and the temporary file is cleaned up.
  fs::create_directory(tmp.path / "taken.png");
  CHECK_THROWS_WITH_AS(hedge::RenderPlan(plan, {}, (tmp.path / "taken.png").string()),
                       doctest::Contains("cannot write"), std::runtime_error);
  CHECK(Listing(tmp.path) == std::vector<std::string>{"taken.png"});
  CHECK(fs::is_empty(tmp.path / "taken.png"));
  // And a good path leaves exactly the image.
  hedge::RenderPlan(plan, {}, (tmp.path / "plan.svg").string());
  CHECK(Listing(tmp.path) == std::vector<std::string>{"plan.svg", "taken.png"});
}

TEST_CASE("RenderConvergence: every shipped scenario's exact reward against a running average") {
  for (const fs::path& path : ShippedScenarioPaths()) {
    CAPTURE(path);
    const double exact = PlanFor(path).evaluation.expected_reward;
    const std::vector<hedge::ConvergenceSeries> series = {
        SyntheticSeries("optimal plan", exact, 1), SyntheticSeries("never switch", exact - 0.3, 2)};
    const std::string svg = hedge::RenderConvergenceToString(series, {}, hedge::ImageFormat::kSvg);
    CHECK(XmlProblem(svg) == "");
    const PngInfo png =
        InspectPng(hedge::RenderConvergenceToString(series, {}, hedge::ImageFormat::kPng));
    CHECK(png.width == 900);
    CHECK(png.height == 700);
    CHECK(png.luminance_variance > 50.0);
    CHECK(
        hedge::RenderConvergenceToString(series, {}, hedge::ImageFormat::kPdf).rfind("%PDF-", 0) ==
        0);
  }
}

TEST_CASE("RenderConvergence: empty or disordered series are refused") {
  CHECK_THROWS_WITH_AS(hedge::RenderConvergenceToString({}, {}, hedge::ImageFormat::kSvg),
                       doctest::Contains("no series"), std::invalid_argument);
  hedge::ConvergenceSeries empty{"empty", {}, 1.0, std::nullopt};
  CHECK_THROWS_WITH_AS(hedge::RenderConvergenceToString({empty}, {}, hedge::ImageFormat::kSvg),
                       doctest::Contains("'empty' has no points"), std::invalid_argument);
  hedge::ConvergenceSeries backwards{
      "backwards", {{1, 0.5}, {3, 0.4}, {2, 0.45}}, std::nullopt, std::nullopt};
  CHECK_THROWS_WITH_AS(hedge::RenderConvergenceToString({backwards}, {}, hedge::ImageFormat::kSvg),
                       doctest::Contains("trials > 3"), std::invalid_argument);
}

TEST_CASE("RenderSweep: every shipped scenario that can be swept gives SVG, PNG and PDF") {
  for (const fs::path& path : ShippedScenarioPaths()) {
    CAPTURE(path);
    const hedge::Scenario scenario = hedge::LoadScenarioFile(path.string());
    if (!CanSweepSurvival(scenario)) continue;
    const hedge::SweepResult sweep =
        hedge::RunSweep(scenario, QuickSweep(scenario), QuickPlanner());
    REQUIRE(sweep.points.size() == 2);
    CHECK(XmlProblem(hedge::RenderSweepToString(sweep, {}, hedge::ImageFormat::kSvg)) == "");
    const PngInfo png = InspectPng(hedge::RenderSweepToString(sweep, {}, hedge::ImageFormat::kPng));
    CHECK(png.width == 900);
    CHECK(png.height == 700);
    CHECK(png.luminance_variance > 100.0);
    CHECK(hedge::RenderSweepToString(sweep, {}, hedge::ImageFormat::kPdf).rfind("%PDF-", 0) == 0);
  }
}

TEST_CASE(
    "RunSweep: r1's first waypoint jumps across the hyperbola as r2's survival rises "
    "(thesis Figure 13)") {
  const hedge::Scenario scenario =
      hedge::LoadScenarioFile((fs::path(HEDGE_SCENARIO_DIR) / "thesis_exp1.yaml").string());
  hedge::SweepSpec spec;
  spec.target = "r2";
  spec.range = {0.0, 1.0, 21};
  const hedge::SweepResult sweep = hedge::RunSweep(scenario, spec);
  CHECK(sweep.watched == 0);
  REQUIRE(sweep.points.size() == 21);
  // r2 certainly dead: r1 heads straight for d2 (45 degrees down-right); certainly alive: d1.
  const double h = 5.0 / std::sqrt(2.0);
  CHECK(sweep.points.front().first_waypoint.x() == doctest::Approx(h).epsilon(1e-6));
  CHECK(sweep.points.front().first_waypoint.y() == doctest::Approx(10 - h).epsilon(1e-6));
  CHECK(sweep.points.back().first_waypoint.x() == doctest::Approx(-h).epsilon(1e-6));
  // p = 0.5 is experiment 1 itself.
  CHECK(sweep.points[10].expected_reward == doctest::Approx(0.659830).epsilon(1e-5));
  REQUIRE(sweep.jumps.size() == 1);
  const hedge::SweepJump& jump = sweep.jumps.front();
  CHECK(jump.low > 0.6);
  CHECK(jump.high < 0.7);
  CHECK(jump.high - jump.low < 1e-6);
  CHECK((jump.after - jump.before).norm() > 1.0);
  // Lemma 3.2.6: the point jumps before it reaches the hyperbola. Just before the jump it is
  // still on d2's side (|d2 - q| - |d1 - q| < M2 - M1 = 5), just after on d1's.
  auto side = [&](const Eigen::Vector2d& q) {
    return (scenario.destinations[1].position - q).norm() -
           (scenario.destinations[0].position - q).norm();
  };
  CHECK(side(jump.before) < 5.0);
  CHECK(side(jump.after) > 5.0);
  // The CSV has a header and one row per value.
  const std::string csv = hedge::ToCsv(sweep);
  CHECK(csv.rfind("parameter,expected_reward,waypoint_x,waypoint_y\n", 0) == 0);
  CHECK(std::count(csv.begin(), csv.end(), '\n') == 22);
}

// The watched robot's first waypoint when the scenario is planned afresh at `value`.
Eigen::Vector2d FirstWaypointAt(const hedge::Scenario& scenario, const hedge::SweepSpec& spec,
                                double value, int robot) {
  const hedge::Plan plan = hedge::Planner().Solve(hedge::ApplySweepValue(scenario, spec, value));
  REQUIRE(plan.tree.node(0).kind == hedge::NodeKind::kDecision);
  return plan.policy.waypoint(plan.tree.node(0).decision_index, robot);
}

TEST_CASE("RunSweep: every suspicious step is bisected; both of thesis_fig14's jumps are found") {
  // Issue 13: with r2's survival swept over 0:1:101, r1's first waypoint jumps twice, at about
  // 0.5175 and 0.6797; only bisecting the largest step found the first.
  const hedge::Scenario scenario =
      hedge::LoadScenarioFile((fs::path(HEDGE_SCENARIO_DIR) / "thesis_fig14.yaml").string());
  hedge::SweepSpec spec;
  spec.target = "r2";
  spec.range = {0.0, 1.0, 101};
  const hedge::SweepResult sweep = hedge::RunSweep(scenario, spec);
  REQUIRE(sweep.jumps.size() == 2);
  CHECK(sweep.jumps[0].low > 0.51);
  CHECK(sweep.jumps[0].high < 0.52);
  CHECK(sweep.jumps[1].low > 0.67);
  CHECK(sweep.jumps[1].high < 0.68);
  for (const hedge::SweepJump& jump : sweep.jumps) {
    CAPTURE(jump.parameter());
    // Located to the bisection tolerance (0.01 / 2^30), and a real discontinuity: planned
    // afresh on either side, the waypoints differ by far more than any continuous move could
    // across so short an interval (r1 moves about 0.05 per 0.01 of p elsewhere).
    const double tolerance = 0.01 / std::pow(2.0, spec.jump_bisections);
    CHECK(jump.high - jump.low <= tolerance * 1.01);
    const Eigen::Vector2d before = FirstWaypointAt(scenario, spec, jump.low, 0);
    const Eigen::Vector2d after = FirstWaypointAt(scenario, spec, jump.high, 0);
    CHECK((after - before).norm() > 0.1);
    CHECK((after - before).norm() > 1e6 * tolerance);
    CHECK((before - jump.before).norm() < 1e-6);
    CHECK((after - jump.after).norm() < 1e-6);
  }
  // The figure breaks the angle curve at both and names both in its subtitle.
  CHECK(XmlProblem(hedge::RenderSweepToString(sweep, {}, hedge::ImageFormat::kSvg)) == "");
}

TEST_CASE("RunSweep: a smooth stretch yields no jump, though its largest step is bisected") {
  // Experiment 1's only jump is at p = 0.6526 (thesis Figure 13); below it r1's waypoint slides
  // continuously along its reach circle.
  const hedge::Scenario scenario =
      hedge::LoadScenarioFile((fs::path(HEDGE_SCENARIO_DIR) / "thesis_exp1.yaml").string());
  hedge::SweepSpec spec;
  spec.target = "r2";
  spec.range = {0.0, 0.6, 13};
  const hedge::SweepResult sweep = hedge::RunSweep(scenario, spec);
  CHECK(sweep.jumps.empty());
  CHECK(sweep.bisected_steps >= 1);
  // Across the jump, a range of the same length finds it.
  spec.range = {0.4, 1.0, 13};
  CHECK(hedge::RunSweep(scenario, spec).jumps.size() == 1);
}

TEST_CASE("RunSweep: progress counts every plan, the scan's and each bisection's") {
  const hedge::Scenario scenario =
      hedge::LoadScenarioFile((fs::path(HEDGE_SCENARIO_DIR) / "thesis_exp1.yaml").string());
  hedge::SweepSpec spec;
  spec.target = "r2";
  spec.range = {0.4, 1.0, 7};
  std::vector<std::pair<std::int64_t, std::int64_t>> calls;
  const hedge::SweepResult sweep =
      hedge::RunSweep(scenario, spec, {}, [&](std::int64_t done, std::int64_t total) {
        calls.emplace_back(done, total);
        return true;
      });
  // One call per plan: 7 scan points, then jump_bisections plans per bisected step (none ends
  // early here: every point has a first waypoint).
  const std::int64_t plans = 7 + std::int64_t{sweep.bisected_steps} * spec.jump_bisections;
  REQUIRE(static_cast<std::int64_t>(calls.size()) == plans);
  for (std::size_t c = 0; c < calls.size(); ++c) {
    CHECK(calls[c].first == static_cast<std::int64_t>(c) + 1);
    CHECK(calls[c].first <= calls[c].second);
  }
  CHECK(calls[6].second == 7);  // during the scan the total is the scan's
  CHECK(calls.back() == std::make_pair(plans, plans));
}

TEST_CASE("RunSweep: a checkpoint time is swept as if each value were in the file") {
  const hedge::Scenario scenario =
      hedge::LoadScenarioFile((fs::path(HEDGE_SCENARIO_DIR) / "thesis_fig14.yaml").string());
  hedge::SweepSpec spec;
  spec.parameter = hedge::SweepParameter::kCheckpoint;
  spec.checkpoint = 2;
  spec.range = {2.5, 4.5, 3};
  spec.jump_bisections = 0;
  CHECK(spec.IsValid(scenario, nullptr));
  const hedge::SweepResult sweep = hedge::RunSweep(scenario, spec);
  REQUIRE(sweep.points.size() == 3);
  CHECK(sweep.target == 1);
  CHECK(sweep.watched == 0);
  for (const hedge::SweepPoint& point : sweep.points) {
    hedge::Scenario edited = scenario;
    edited.checkpoints = {2.0, point.parameter, 4.8, 6.0};
    CHECK(point.expected_reward == hedge::Planner().Solve(edited).evaluation.expected_reward);
  }
  // tau_2 must stay strictly between tau_1 = 2 and tau_3 = 4.8: the offending value is named.
  hedge::SweepSpec bad = spec;
  bad.range = {2.5, 4.8, 3};
  CHECK_THROWS_WITH_AS(hedge::RunSweep(scenario, bad), doctest::Contains("tau_2 = 4.8"),
                       std::invalid_argument);
  bad.range = {1.0, 3.0, 3};
  CHECK_THROWS_WITH_AS(hedge::RunSweep(scenario, bad), doctest::Contains("tau_2 = 1 breaks"),
                       std::invalid_argument);
  bad = spec;
  bad.checkpoint = 5;
  CHECK_THROWS_WITH_AS(hedge::RunSweep(scenario, bad), doctest::Contains("J = 5"),
                       std::invalid_argument);
  // The first checkpoint must stay above 0; the last may move out freely.
  bad = spec;
  bad.checkpoint = 1;
  bad.range = {0.0, 1.0, 3};
  CHECK_THROWS_WITH_AS(hedge::RunSweep(scenario, bad), doctest::Contains("tau_1 = 0"),
                       std::invalid_argument);
  hedge::SweepSpec last = spec;
  last.checkpoint = 4;
  last.range = {5.0, 60.0, 2};
  CHECK(last.IsValid(scenario, nullptr));
  CHECK(XmlProblem(hedge::RenderSweepToString(sweep, {}, hedge::ImageFormat::kSvg)) == "");
}

TEST_CASE("ParseSweepRange: LO:HI:N, with messages naming what is wrong") {
  const hedge::SweepRange range = hedge::ParseSweepRange("0:1:51");
  CHECK(range.low == 0.0);
  CHECK(range.high == 1.0);
  CHECK(range.count == 51);
  const std::vector<double> values = range.Values();
  REQUIRE(values.size() == 51);
  CHECK(values.front() == 0.0);
  CHECK(values[25] == doctest::Approx(0.5));
  CHECK(values.back() == 1.0);
  CHECK_THROWS_WITH_AS(hedge::ParseSweepRange("0:1"), doctest::Contains("range '0:1'"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(hedge::ParseSweepRange("0:x:5"), doctest::Contains("HI 'x'"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(hedge::ParseSweepRange("0:1:1"), doctest::Contains("N = 1"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(hedge::ParseSweepRange("0:1:2.5"), doctest::Contains("N = 2.5"),
                       std::invalid_argument);
}

TEST_CASE("SweepSpec: survival maps to a rate at the last checkpoint; bad specs are named") {
  const hedge::Scenario scenario =
      hedge::LoadScenarioFile((fs::path(HEDGE_SCENARIO_DIR) / "thesis_exp3.yaml").string());
  hedge::SweepSpec spec;
  spec.target = "r2";
  CHECK(spec.IsValid(scenario, nullptr));
  CHECK(hedge::ApplySweepValue(scenario, spec, 0.5).robots[1].failure_rate.rate() ==
        doctest::Approx(std::log(2.0) / 6.0));
  CHECK(hedge::ApplySweepValue(scenario, spec, 1.0).robots[1].failure_rate == 0.0);
  CHECK(hedge::ApplySweepValue(scenario, spec, 0.0).robots[1].failure_rate.rate() ==
        doctest::Approx(-std::log(1e-9) / 6.0));
  CHECK(hedge::ApplySweepValue(scenario, spec, 0.0).robots[0].failure_rate ==
        scenario.robots[0].failure_rate);

  hedge::SweepSpec unknown = spec;
  unknown.target = "r9";
  CHECK_THROWS_WITH_AS(hedge::RunSweep(scenario, unknown), doctest::Contains("'r9'"),
                       std::invalid_argument);
  hedge::SweepSpec too_high = spec;
  too_high.range = {0.0, 2.0, 5};
  CHECK_THROWS_WITH_AS(hedge::RunSweep(scenario, too_high), doctest::Contains("survival range 0:2"),
                       std::invalid_argument);
  hedge::SweepSpec reward;
  reward.parameter = hedge::SweepParameter::kReward;
  reward.target = "d2";
  reward.range = {10.0, 30.0, 3};
  CHECK(reward.IsValid(scenario, nullptr));
  CHECK(hedge::ApplySweepValue(scenario, reward, 30.0).destinations[1].reward == 30.0);
  hedge::Scenario no_checkpoints = scenario;
  no_checkpoints.checkpoints.clear();
  CHECK_THROWS_WITH_AS(hedge::RunSweep(no_checkpoints, spec), doctest::Contains("no checkpoint"),
                       std::invalid_argument);
}

TEST_CASE("SecondDestinationRegion: the boundary is the level set of eq. (17)") {
  const hedge::Scenario scenario =
      hedge::LoadScenarioFile((fs::path(HEDGE_SCENARIO_DIR) / "thesis_exp1.yaml").string());
  const Eigen::Vector2d d1 = scenario.destinations[0].position;
  const Eigen::Vector2d d2 = scenario.destinations[1].position;
  using Kind = hedge::internal::PreferenceRegion::Kind;
  const hedge::internal::PreferenceRegion region =
      hedge::internal::SecondDestinationRegion(scenario, 1.0, {0, 5}, 20);
  REQUIRE(region.kind == Kind::kSplit);
  CHECK(region.offset == 5.0);
  for (const Eigen::Vector2d& q : region.boundary) {
    CHECK((d2 - q).norm() - (d1 - q).norm() == doctest::Approx(5.0).epsilon(1e-9));
  }
  // The vertex lies on the segment between the foci, 2.5 left of the midpoint (d1's side).
  CHECK(region.boundary[region.boundary.size() / 2].x() == doctest::Approx(-2.5));
  // Reaching beyond the requested disc.
  CHECK((region.boundary.front() - Eigen::Vector2d(0, 5)).norm() > 20);
  // Twice the speed doubles the offset: d2's region grows toward d1.
  CHECK(hedge::internal::SecondDestinationRegion(scenario, 2.0, {0, 5}, 20).offset == 10.0);
  // Thesis Figure 12: a reward gap of 20 with destinations 20 apart: d2 everywhere.
  hedge::Scenario figure12 = scenario;
  figure12.destinations[1].reward = 30.0;
  CHECK(hedge::internal::SecondDestinationRegion(figure12, 1.0, {0, 5}, 20).kind ==
        Kind::kSecondEverywhere);
  figure12.destinations[1].reward = -10.0;
  CHECK(hedge::internal::SecondDestinationRegion(figure12, 1.0, {0, 5}, 20).kind ==
        Kind::kFirstEverywhere);
}

TEST_CASE("PreferredDestination: three destinations, each point given the largest lone reward") {
  hedge::Scenario scenario =
      hedge::LoadScenarioFile((fs::path(HEDGE_SCENARIO_DIR) / "thesis_exp1.yaml").string());
  scenario.destinations.push_back({"d3", {0.0, 20.0}, 12.0});
  scenario.time_cost = 0.7;
  const double speed = 1.5;
  const Eigen::Vector2d lo(-20, -10);
  const Eigen::Vector2d hi(20, 25);
  const int columns = 41;
  const int rows = 29;
  const std::vector<int> grid =
      hedge::internal::PreferenceGrid(scenario, speed, lo, hi, columns, rows);
  REQUIRE(grid.size() == static_cast<std::size_t>(columns * rows));
  std::vector<int> seen(3, 0);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < columns; ++c) {
      // Directly: the cell's centre, and M_d - c |d - q| / v for each destination by hand.
      const double x = -20 + 40.0 * (c + 0.5) / columns;
      const double y = -10 + 35.0 * (r + 0.5) / rows;
      int best = -1;
      double best_reward = -1e300;
      for (int j = 0; j < 3; ++j) {
        const hedge::Destination& d = scenario.destinations[j];
        const double reward =
            d.reward - 0.7 * std::hypot(d.position.x() - x, d.position.y() - y) / speed;
        if (reward > best_reward) {
          best = j;
          best_reward = reward;
        }
      }
      CAPTURE(x);
      CAPTURE(y);
      CHECK(grid[static_cast<std::size_t>(r) * columns + c] == best);
      ++seen[best];
    }
  }
  // The box is chosen so that every destination wins somewhere.
  CHECK(seen[0] > 0);
  CHECK(seen[1] > 0);
  CHECK(seen[2] > 0);
  // With two destinations the preference is the side of the eq. (17) hyperbola.
  const hedge::Scenario two =
      hedge::LoadScenarioFile((fs::path(HEDGE_SCENARIO_DIR) / "thesis_exp1.yaml").string());
  for (const Eigen::Vector2d& q : {Eigen::Vector2d(0, 5), Eigen::Vector2d(-6, 0),
                                   Eigen::Vector2d(-2, 10), Eigen::Vector2d(8, -3)}) {
    const bool second =
        (two.destinations[1].position - q).norm() - (two.destinations[0].position - q).norm() < 5.0;
    CHECK(hedge::internal::PreferredDestination(two, 1.0, q) == (second ? 1 : 0));
  }
}

TEST_CASE("LabelPlacer: boxes it places as free are pairwise disjoint and inside the bounds") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> coordinate(0, 300);
  hedge::internal::LabelPlacer placer;
  const hedge::internal::Rect bounds{0, 0, 300, 300};
  std::vector<hedge::internal::Rect> placed;
  for (int k = 0; k < 200; ++k) {
    const Eigen::Vector2d p(coordinate(rng), coordinate(rng));
    if (const auto box = placer.TryPlace(hedge::internal::AroundPoint(p, 30, 12, 3), bounds)) {
      placed.push_back(*box);
    }
  }
  CHECK(placed.size() > 20);
  for (std::size_t a = 0; a < placed.size(); ++a) {
    CHECK(placed[a].x >= 0);
    CHECK(placed[a].right() <= 300);
    for (std::size_t b = a + 1; b < placed.size(); ++b) CHECK_FALSE(placed[a].Overlaps(placed[b]));
  }
}

TEST_CASE(
    "RenderPlan: at 480 x 360 nothing is drawn beyond the surface, for every shipped scenario") {
  hedge::RenderOptions small;
  small.width = 480;
  small.height = 360;
  for (const fs::path& path : ShippedScenarioPaths()) {
    CAPTURE(path);
    const auto canvas = hedge::internal::Canvas::Recording(480, 360);
    hedge::internal::DrawPlanFigure(*canvas, PlanFor(path), small);
    const hedge::internal::Rect ink = canvas->InkExtents();
    CHECK(ink.w > 100);
    CHECK(ink.x >= 0);
    CHECK(ink.y >= 0);
    CHECK(ink.right() <= 480);
    CHECK(ink.bottom() <= 360);
  }
  // Half the font scale allows a 252 x 180 pt PDF (a journal column), laid out the same way.
  hedge::RenderOptions column;
  column.width = 252;
  column.height = 180;
  column.font_scale = 0.5;
  CHECK(column.IsValid(nullptr));
  const std::string pdf =
      hedge::RenderPlanToString(ThesisPlan("thesis_exp1.yaml"), column, hedge::ImageFormat::kPdf);
  CHECK(pdf.find("/MediaBox [ 0 0 252 180 ]") != std::string::npos);
  column.width = 200;
  std::string why;
  CHECK_FALSE(column.IsValid(&why));
  CHECK(why.find("width = 200") != std::string::npos);
}

TEST_CASE("RenderPlan: the labels as placed never overlap and stay on the map, even at k = 64") {
  struct Case {
    std::string name;
    hedge::Plan plan;
    hedge::RenderOptions::PlanLayout layout = hedge::RenderOptions::PlanLayout::kAuto;
  };
  std::vector<Case> cases;
  cases.push_back({"thesis_fig14 at k = 64, planned",
                   hedge::Planner().Solve(WithCheckpoints("thesis_fig14.yaml", 64))});
  cases.push_back(
      {"three_robots at k = 64", BaselinePlan(WithCheckpoints("three_robots.yaml", 64))});
  cases.push_back(
      {"three_robots, planned", PlanFor(fs::path(HEDGE_SCENARIO_DIR) / "three_robots.yaml")});
  cases.push_back({"experiment 2 (shared start)", ThesisPlan("thesis_exp2.yaml")});
  for (const Case& c : cases) {
    const hedge::Scenario& s = c.plan.scenario;
    for (const auto& [width, height] : {std::pair{480, 360}, std::pair{900, 700}}) {
      for (int every : {0, 1, 4}) {
        CAPTURE(c.name);
        CAPTURE(width);
        CAPTURE(every);
        hedge::RenderOptions options;
        options.width = width;
        options.height = height;
        options.label_every = every;
        const auto canvas = hedge::internal::Canvas::Recording(width, height);
        const hedge::internal::PlanLabels placed =
            hedge::internal::PlacePlanLabels(*canvas, c.plan, options);
        const hedge::internal::Rect& map = placed.map;
        CHECK(map.x >= 0);
        CHECK(map.y >= 0);
        CHECK(map.right() <= width);
        CHECK(map.bottom() <= height);
        int names = 0;
        int waypoint_labels = 0;
        int route_labels = 0;
        for (std::size_t a = 0; a < placed.labels.size(); ++a) {
          const hedge::internal::PlacedLabel& label = placed.labels[a];
          CAPTURE(label.text);
          // Inside the map, which the figure clips its labels to.
          CHECK(label.box.w > 0);
          CHECK(label.box.x >= map.x);
          CHECK(label.box.y >= map.y);
          CHECK(label.box.right() <= map.right());
          CHECK(label.box.bottom() <= map.bottom());
          for (std::size_t b = a + 1; b < placed.labels.size(); ++b) {
            CAPTURE(placed.labels[b].text);
            CHECK_FALSE(label.box.Overlaps(placed.labels[b].box));
          }
          if (label.frame) {
            ++route_labels;
          } else if (label.text.size() >= 2 && label.text[0] == 'P' &&
                     std::isdigit(static_cast<unsigned char>(label.text[1]))) {
            ++waypoint_labels;
          } else {
            ++names;
          }
        }
        // Not by leaving labels out: every name, a route's chance and waypoints are written.
        CHECK(names == s.num_robots() + s.num_destinations());
        CHECK(route_labels >= 1);
        CHECK(waypoint_labels >= s.num_robots());
      }
    }
  }
}

TEST_CASE("ArrowIntoDestination: along the last move, clear of both markers, never degenerate") {
  const hedge::internal::Style style;
  const Eigen::Vector2d b(400, 300);
  // The head as drawn: its tip, and its base's two corners (DrawArrowHead's triangle).
  auto check = [&](const std::vector<Eigen::Vector2d>& path, const Eigen::Vector2d& along) {
    const hedge::internal::ArrowHeadGeometry head =
        hedge::internal::ArrowIntoDestination(path, style);
    REQUIRE(head.tip.allFinite());
    REQUIRE(head.direction.allFinite());
    CHECK(head.direction.norm() == doctest::Approx(1.0));
    CHECK(head.direction.dot(along.normalized()) == doctest::Approx(1.0));
    CHECK(head.length >= 6.0);
    CHECK(head.length <= style.arrow_head);
    // The tip points at the destination from outside its square.
    const Eigen::Vector2d& end = path.back();
    CHECK((end - head.tip).dot(head.direction) == doctest::Approx((end - head.tip).norm()));
    CHECK((head.tip - end).cwiseAbs().maxCoeff() > style.destination_half + 1);
    // Neither the tip nor any of the head is under the start marker.
    const Eigen::Vector2d base = head.tip - head.length * head.direction;
    const double start_radius = hedge::internal::StartMarkerRadius(style);
    CHECK((head.tip - path.front()).norm() >= start_radius);
    CHECK(hedge::internal::DistanceToSegment(path.front(), base, head.tip) >= start_radius);
    return head;
  };
  SUBCASE("far from the destination: a full head at the marker") {
    const auto head = check({b + Eigen::Vector2d(0, -200), b}, {0, 1});
    CHECK(head.length == style.arrow_head);
    CHECK((b - head.tip).norm() == doctest::Approx(style.destination_half + 3));
  }
  SUBCASE("the start beside the destination, at a slant, a few pixels away or touching it") {
    for (double distance : {30.0, 20.0, 12.0, 5.0, 1.0, 0.01, 1e-6}) {
      CAPTURE(distance);
      const Eigen::Vector2d along(3, -4);  // towards the destination, upwards and right
      check({b - distance * along.normalized(), b}, along);
    }
  }
  SUBCASE("the start exactly at the destination: a head above it, pointing down at it") {
    check({b, b}, {0, 1});
    check({b}, {0, 1});
  }
  SUBCASE("in the plan figure: r2 of experiment 1 starting beside d2, or on it") {
    for (double above : {3.0, 0.3, 1e-3, 1e-7, 0.0}) {
      CAPTURE(above);
      hedge::Scenario s =
          hedge::LoadScenarioFile((fs::path(HEDGE_SCENARIO_DIR) / "thesis_exp1.yaml").string());
      s.robots[1].start = s.destinations[1].position + Eigen::Vector2d(0.2 * above, above);
      const hedge::Plan plan = hedge::Planner().Solve(s);
      for (const auto& [width, height] : {std::pair{480, 360}, std::pair{900, 700}}) {
        const auto canvas = hedge::internal::Canvas::Recording(width, height);
        int heads = 0;
        for (const hedge::internal::PlanArrow& arrow :
             hedge::internal::PlacePlanArrows(*canvas, plan, {})) {
          if (arrow.robot != 1) continue;
          ++heads;
          CHECK(arrow.destination == 1);
          REQUIRE(arrow.way.size() >= 2);
          // The page's y runs down; the axes have one scale.
          const Eigen::Vector2d approach(-0.2 * above, above);
          const auto head = check(arrow.way, above > 0 ? approach : Eigen::Vector2d(0, 1));
          CHECK(head.tip.isApprox(arrow.head.tip));
        }
        CHECK(heads >= 1);  // r2 finishes at d2 (or drives there): its arrow is drawn
      }
    }
  }
  SUBCASE("a zero-length last segment: the head follows the segment before it") {
    // From the start right, then down to the destination, where the last waypoint already is.
    check({{200, 100}, {400, 100}, b, b}, {0, 1});
    check({{200, 100}, {400, 100}, {400, 100}, b, b, b}, {0, 1});
    // ... and the way back onto the start: the start lies on the destination.
    check({b, {400, 100}, b}, {0, 1});
  }
}

TEST_CASE("SweepStartMarkers: robots sharing a start are both drawn, as slices of one marker") {
  hedge::internal::Axes map;
  map.area = {0, 0, 400, 400};
  map.x_min = -20;
  map.x_max = 20;
  map.y_min = -20;
  map.y_max = 20;
  for (const char* file : {"thesis_exp2.yaml", "thesis_exp1.yaml"}) {
    CAPTURE(file);
    const hedge::Scenario scenario =
        hedge::LoadScenarioFile((fs::path(HEDGE_SCENARIO_DIR) / file).string());
    const bool shared = (scenario.robots[0].start - scenario.robots[1].start).norm() == 0;
    const hedge::SweepResult sweep =
        hedge::RunSweep(scenario, QuickSweep(scenario), QuickPlanner());
    const std::vector<hedge::internal::StartMarker> markers =
        hedge::internal::SweepStartMarkers(sweep, map);
    // The swept robot (r2) and the watched one (r1), each with its own marker.
    REQUIRE(markers.size() == 2);
    CHECK(markers[0].robot != markers[1].robot);
    for (const hedge::internal::StartMarker& marker : markers) {
      CHECK(marker.centre.isApprox(map.ToScreen(scenario.robots[marker.robot].start)));
      CHECK(marker.radius > 5);
      CHECK(marker.whole == !shared);
    }
    double covered = 0.0;
    for (const hedge::internal::StartMarker& marker : markers) {
      CHECK(marker.to_angle > marker.from_angle);
      covered += marker.to_angle - marker.from_angle;
    }
    if (shared) {
      // Two halves: disjoint, and one disc between them.
      CHECK(covered == doctest::Approx(2 * std::numbers::pi));
      CHECK((markers[0].to_angle <= markers[1].from_angle ||
             markers[1].to_angle <= markers[0].from_angle));
    } else {
      CHECK(covered == doctest::Approx(4 * std::numbers::pi));
    }
  }
  // A reward sweep draws the watched robot only.
  const hedge::Scenario exp2 =
      hedge::LoadScenarioFile((fs::path(HEDGE_SCENARIO_DIR) / "thesis_exp2.yaml").string());
  hedge::SweepSpec reward;
  reward.parameter = hedge::SweepParameter::kReward;
  reward.target = "d2";
  reward.range = {14.0, 16.0, 2};
  reward.jump_bisections = 0;
  const auto markers =
      hedge::internal::SweepStartMarkers(hedge::RunSweep(exp2, reward, QuickPlanner()), map);
  REQUIRE(markers.size() == 1);
  CHECK(markers[0].whole);
}

TEST_CASE("RenderPlan: an empty title draws no title and no subtitle") {
  const hedge::Plan plan = ThesisPlan("thesis_exp1.yaml");
  hedge::RenderOptions untitled;
  untitled.title = "";
  const std::string with = hedge::RenderPlanToString(plan, {}, hedge::ImageFormat::kSvg);
  const std::string without = hedge::RenderPlanToString(plan, untitled, hedge::ImageFormat::kSvg);
  // Cairo writes one <use> per glyph: the title "thesis-experiment-1: expected reward 0.6598"
  // and the subtitle have 36 + 58 visible characters.
  CHECK(Occurrences(with, "<use") - Occurrences(without, "<use") >= 36 + 58);
  // And nothing at all in the top 8 pixels, where the title would start.
  const auto canvas = hedge::internal::Canvas::Recording(900, 700);
  hedge::internal::DrawPlanFigure(*canvas, plan, untitled);
  CHECK(canvas->InkExtents().y >= 8);
  // A title of its own is drawn in place of the default.
  hedge::RenderOptions titled;
  titled.title = "Experiment 1";
  CHECK(Occurrences(hedge::RenderPlanToString(plan, titled, hedge::ImageFormat::kSvg), "<use") <
        Occurrences(with, "<use"));
}

TEST_CASE("RenderPlan: --min-probability hides the segments of less probable knowledge states") {
  const hedge::Plan& plan = PlanFor(fs::path(HEDGE_SCENARIO_DIR) / "thesis_fig14.yaml");
  for (double p : {0.0, 0.05, 0.3, 0.9}) {
    CAPTURE(p);
    hedge::RenderOptions options;
    options.min_probability = p;
    int expected = 0;
    for (int id : plan.tree.decision_nodes()) {
      if (plan.tree.node(id).probability >= p) expected += hedge::Count(plan.tree.node(id).alive);
    }
    const std::string svg = hedge::RenderPlanToString(plan, options, hedge::ImageFormat::kSvg);
    CHECK(Occurrences(svg, "stroke-linejoin:bevel") == expected);
  }
}

TEST_CASE("RenderConvergence: identical series are drawn once, with one legend entry") {
  // Issue 21: 5 of 11 policies in experiment 1 give the same curve; drawn 5 times on top of each
  // other they read as one unexplained curve.
  hedge::ConvergenceSeries a = SyntheticSeries("plan", 0.4289, 1);
  hedge::ConvergenceSeries same = a;
  same.label = "toward:r1=d2";
  const hedge::ConvergenceSeries other = SyntheticSeries("reactive", 0.3, 2);
  const std::string merged =
      hedge::RenderConvergenceToString({a, same, other}, {}, hedge::ImageFormat::kSvg);
  const std::string distinct =
      hedge::RenderConvergenceToString({a, other}, {}, hedge::ImageFormat::kSvg);
  // Two exact lines and two legend samples, as for the two distinct series alone.
  CHECK(Occurrences(merged, "stroke-dasharray:1.5,3") == 4);
  CHECK(Occurrences(distinct, "stroke-dasharray:1.5,3") == 4);
  const std::string three = hedge::RenderConvergenceToString(
      {a, SyntheticSeries("x", 0.2, 3), other}, {}, hedge::ImageFormat::kSvg);
  CHECK(Occurrences(three, "stroke-dasharray:1.5,3") == 6);
}

TEST_CASE("RenderConvergence: 16 series, each with its standard error band and its own look") {
  std::vector<hedge::ConvergenceSeries> series;
  for (int k = 0; k < 16; ++k) {
    hedge::ConvergenceSeries one = SyntheticSeries(fmt::format("policy {}", k), 0.1 * k, k + 1);
    one.standard_deviation = 5.0;
    series.push_back(std::move(one));
  }
  const std::string svg = hedge::RenderConvergenceToString(series, {}, hedge::ImageFormat::kSvg);
  CHECK(XmlProblem(svg) == "");
  // The exact lines dotted (16 lines and 16 legend samples); the curves solid, but for the 4
  // past the 12 colours, dash-dotted (curve and sample): no curve looks like an exact line.
  CHECK(Occurrences(svg, "stroke-dasharray:1.5,3") == 32);
  CHECK(Occurrences(svg, "stroke-dasharray:12,3,2,3") == 8);
  CHECK(Occurrences(svg, "stroke-dasharray:") == 40);
  // Nothing beyond the surface, the legend included (it sits beside the plot, not on it).
  const auto canvas = hedge::internal::Canvas::Recording(900, 700);
  hedge::internal::DrawConvergenceFigure(*canvas, series, {});
  const hedge::internal::Rect ink = canvas->InkExtents();
  CHECK(ink.right() <= 900);
  CHECK(ink.bottom() <= 700);
}

// Issue 21: the figure as drawn at paper sizes, 2 to 6 robots.
double BoxDistance(const hedge::internal::Rect& box, const Eigen::Vector2d& p) {
  const double dx = std::max({box.x - p.x(), 0.0, p.x() - box.right()});
  const double dy = std::max({box.y - p.y(), 0.0, p.y() - box.bottom()});
  return std::hypot(dx, dy);
}
double PointToSegment(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                      const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double t =
      ab.squaredNorm() > 0 ? std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

TEST_CASE(
    "RenderPlan: from 240 x 180 pt to the default, 2-6 robots, every label names its own mark") {
  struct Case {
    std::string name;
    hedge::Plan plan;
    hedge::RenderOptions::PlanLayout layout = hedge::RenderOptions::PlanLayout::kAuto;
  };
  std::vector<Case> cases;
  cases.push_back({"thesis_fig14", PlanFor(fs::path(HEDGE_SCENARIO_DIR) / "thesis_fig14.yaml")});
  cases.push_back({"thesis_exp3", ThesisPlan("thesis_exp3.yaml")});
  cases.push_back({"three_robots", PlanFor(fs::path(HEDGE_SCENARIO_DIR) / "three_robots.yaml")});
  cases.push_back({"four_robots", PlanFor(fs::path(HEDGE_SCENARIO_DIR) / "four_robots.yaml")});
  // n robots on y = 12 above n destinations on y = 0, 6 apart from x = first.
  const auto row = [](const std::string& name, int n, int first) {
    std::string text = "name: " + name + "\ncheckpoints: [2.0, 4.0]\nrobots:\n";
    for (int i = 0; i < n; ++i) {
      text += fmt::format(
          "  - {{name: r{}, start: [{}, 12.0], survival: {{probability: {}, time: 6.0}}}}\n", i + 1,
          first + 6 * i, 0.5 + 0.08 * i);
    }
    text += "destinations:\n";
    for (int j = 0; j < n; ++j) {
      text += fmt::format("  - {{name: d{}, position: [{}, 0.0], reward: {}}}\n", j + 1,
                          first + 6 * j, 8 + 2 * j);
    }
    return text;
  };
  const std::string six = row("six", 6, -15);
  cases.push_back({"six robots", hedge::Planner(QuickPlanner()).Solve(hedge::ParseScenario(six))});
  // ... and as one map per robot (the default from kPerRobotFrom robots, drawn here at 6).
  cases.push_back(
      {"six robots, per robot", cases.back().plan, hedge::RenderOptions::PlanLayout::kPerRobot});
  const std::string five = row("five", 5, -12);
  cases.push_back({"five robots", BaselinePlan(hedge::ParseScenario(five))});
  for (const Case& c : cases) {
    for (const FigureSize& size :
         {FigureSize{240, 180, 0.5}, FigureSize{252, 180, 0.5}, FigureSize{360, 270, 0.75},
          FigureSize{480, 360, 1.0}, FigureSize{640, 480, 1.0}, FigureSize{900, 700, 1.0}}) {
      CAPTURE(c.name);
      CAPTURE(size.width);
      hedge::internal::PlanLabels drawn;
      const auto canvas = DrawRecorded(c.plan, size, &drawn, c.layout);
      const hedge::internal::Rect ink = canvas->InkExtents();
      CHECK(ink.x >= -0.5);
      CHECK(ink.y >= -0.5);
      CHECK(ink.right() <= size.width + 0.5);
      CHECK(ink.bottom() <= size.height + 0.5);
      // The legend: everything (the shading included) in at most a quarter of the figure.
      CHECK(drawn.legend_entries == drawn.legend_wanted);
      CHECK(drawn.legend.w * drawn.legend.h <= 0.25 * canvas->width() * canvas->height());
      // What is drawn, read off the plan and the marks as drawn, each has its legend entry.
      const hedge::Scenario& s = c.plan.scenario;
      auto explained = [&](std::string_view what) {
        return std::any_of(drawn.legend_labels.begin(), drawn.legend_labels.end(),
                           [&](const std::string& l) { return l.find(what) != std::string::npos; });
      };
      CHECK(explained("destination"));
      if (s.num_destinations() >= 2) {
        CHECK(explained("no-failure pref"));  // the shading (RenderOptions::show_hyperbola)
        CHECK(explained("indifference"));     // the eq. (17) border
      }
      if (c.plan.tree.num_decision_nodes() > 0) {
        CHECK(explained("waypoint path"));
        CHECK(explained("reach circle"));
      }
      if (!drawn.arrows.empty()) CHECK(explained("route"));
      if (!c.plan.evaluation.finishes.empty()) CHECK(explained("sent to finish"));
      int waypoint_labels = 0;
      int route_labels = 0;
      int names = 0;
      // Each label names a mark of its own map (one map, or one per robot).
      REQUIRE(!drawn.panels.empty());
      for (const hedge::internal::PlanPanel& panel : drawn.panels) {
        CAPTURE(panel.robot);
        // From 640 x 480 on, every map writes a percentage (at column size one per robot leaves
        // some maps' short arrows without room: not guaranteed there).
        if (size.width >= 640 && !panel.arrows.empty()) {
          CHECK(std::any_of(panel.labels.begin(), panel.labels.end(),
                            [](const hedge::internal::PlacedLabel& l) { return l.arrow; }));
        }
        for (const hedge::internal::PlacedLabel& label : panel.labels) {
          CAPTURE(label.text);
          // On its map: no label leaves it for a neighbour's.
          CHECK(label.box.x >= panel.map.x - 1e-9);
          CHECK(label.box.right() <= panel.map.right() + 1e-9);
          CHECK(label.box.y >= panel.map.y - 1e-9);
          CHECK(label.box.bottom() <= panel.map.bottom() + 1e-9);
          if (panel.robot >= 0) CHECK((label.robot == panel.robot || label.robot == -1));
          // A chance that rounds to 0.0% says nothing: never written.
          CHECK(label.text != "0.0%");
          if (label.dot) {
            ++waypoint_labels;
            // Nearer its own dot than any other (dots a few pixels apart are one blot).
            const double own = BoxDistance(label.box, *label.dot);
            for (const Eigen::Vector2d& q : panel.dots) {
              if ((q - *label.dot).norm() > 4.0) CHECK(BoxDistance(label.box, q) > own);
            }
          }
          if (label.mark) {
            ++names;
            // A name nearer its own marker than any other start or destination.
            const double own = BoxDistance(label.box, *label.mark);
            for (const Eigen::Vector2d& q : panel.markers) {
              if ((q - *label.mark).norm() > 4.0) CHECK(BoxDistance(label.box, q) > own);
            }
          }
          if (label.arrow) {
            ++route_labels;
            const Eigen::Vector2d centre(label.box.x + label.box.w / 2,
                                         label.box.y + label.box.h / 2);
            const double own = PointToSegment(centre, label.arrow->first, label.arrow->second);
            for (const auto& [a, b] : panel.arrows) {
              if ((a - label.arrow->first).norm() < 1e-9 &&
                  (b - label.arrow->second).norm() < 1e-9) {
                continue;
              }
              CHECK(PointToSegment(centre, a, b) > own);
            }
            // In its robot's colour.
            REQUIRE(label.frame);
            const hedge::internal::Color robot = hedge::internal::RobotColor(label.robot);
            CHECK(label.frame->r == robot.r);
            CHECK(label.frame->g == robot.g);
            CHECK(label.frame->b == robot.b);
          }
        }
      }
      // Not by leaving everything out: a meaningful route chance (never 0.0%) is written at
      // every size, six robots in a column figure included (on one map and on one per robot),
      // and every destination a route goes to is named on some map.
      CHECK(route_labels >= 1);
      CHECK(waypoint_labels >= 1);
      CHECK(names >= 1);
      {
        std::string texts;
        for (const auto& l : drawn.labels) {
          if (l.arrow) texts += l.text + " ";
        }
        MESSAGE(c.name << " at " << size.width << ": " << drawn.panels.size() << " map(s), "
                       << drawn.arrows.size() << " arrows, route % written: " << texts << "; Pj "
                       << waypoint_labels << ", names " << names);
      }
    }
  }
}

TEST_CASE("RenderPlan: k = 1,024, two robots: one arrow per robot and destination, path solid") {
  const hedge::Plan plan = BaselinePlan(WithCheckpoints("thesis_exp1.yaml", 1024));
  const int n = plan.scenario.num_robots();
  const int m = plan.scenario.num_destinations();
  // Independently: each robot's completion chance at each destination, summed over the
  // outcomes (the routes the figure aggregates).
  std::map<std::pair<int, int>, double> summed;
  for (const hedge::Outcome& outcome : plan.evaluation.outcomes) {
    for (const hedge::Route& route : outcome.routes) {
      summed[{route.robot, route.destination}] += route.completion_probability;
    }
  }
  REQUIRE(plan.evaluation.outcomes.size() > 1000);  // a route from (nearly) every checkpoint
  // The all-alive path: from the root, the decision child where nobody has failed.
  std::vector<bool> all_alive(plan.tree.num_nodes(), false);
  for (int id = 0; id >= 0;) {
    all_alive[id] = true;
    const hedge::BeliefNode& node = plan.tree.node(id);
    int next = -1;
    for (int c = node.first_child; c < node.first_child + node.num_children; ++c) {
      if (plan.tree.node(c).kind == hedge::NodeKind::kDecision &&
          plan.tree.node(c).alive == plan.tree.node(0).alive) {
        next = c;
      }
    }
    id = next;
  }
  for (const FigureSize& size : {FigureSize{240, 180, 0.5}, FigureSize{900, 700, 1.0}}) {
    CAPTURE(size.width);
    hedge::internal::PlanLabels drawn;
    const auto canvas = DrawRecorded(plan, size, &drawn);
    CHECK(drawn.routes_aggregated);
    REQUIRE(drawn.panels.size() == 1);
    const hedge::internal::PlanPanel& panel = drawn.panels[0];
    // At most one arrow per robot and destination (and the finish orders' own).
    std::size_t finish_routes = 0;
    for (const hedge::Outcome& finish : plan.evaluation.finishes) {
      finish_routes += finish.routes.size();
    }
    CHECK(panel.arrows.size() <= static_cast<std::size_t>(n * m) + finish_routes);
    // Each robot's percentage is its summed chance at that destination, >= the 1% default.
    int route_labels = 0;
    for (const hedge::internal::PlacedLabel& label : panel.labels) {
      if (!label.arrow) continue;
      ++route_labels;
      bool names_a_sum = false;
      for (int d = 0; d < m; ++d) {
        const double p = summed[{label.robot, d}];
        if (label.text == hedge::internal::Percent(p)) names_a_sum = p >= 0.01;
      }
      // (or a finish order's own chance: those are not aggregated)
      for (const hedge::Outcome& finish : plan.evaluation.finishes) {
        for (const hedge::Route& route : finish.routes) {
          if (route.robot == label.robot &&
              label.text == hedge::internal::Percent(route.completion_probability)) {
            names_a_sum = true;
          }
        }
      }
      CAPTURE(label.text);
      CHECK(names_a_sum);
    }
    CHECK(route_labels >= 1);
    // The all-alive path: one solid stroke per node and robot, at least 2.4 wide.
    int solid = 0;
    for (const hedge::internal::DrawnSegment& segment : panel.segments) {
      if (!all_alive[segment.node]) continue;
      ++solid;
      CHECK(segment.width >= 2.4);
      CHECK(segment.alpha == 1.0);
    }
    CHECK(solid >= 1000 * n);
  }
  // Asked for, every route gets its own arrow again.
  hedge::RenderOptions each;
  each.route_arrows = hedge::RenderOptions::RouteArrows::kEach;
  const auto canvas = hedge::internal::Canvas::Recording(each.width, each.height);
  hedge::internal::PlanLabels drawn;
  hedge::internal::DrawPlanFigure(*canvas, plan, each, &drawn);
  CHECK_FALSE(drawn.routes_aggregated);
  CHECK(drawn.arrows.size() > 1000);
}

TEST_CASE("RenderPlan: from kPerRobotFrom robots on, one map per robot by default") {
  for (int n : {2, 4, 6, 8, 9, 10}) {
    CAPTURE(n);
    std::string yaml = "checkpoints: [2.0, 4.0]\nrobots:\n";
    for (int i = 0; i < n; ++i) {
      yaml += fmt::format("  - {{name: r{}, start: [{}, 12.0], failure_rate: 0.1}}\n", i + 1,
                          -15 + 6 * i);
    }
    yaml += "destinations:\n";
    for (int j = 0; j < n; ++j) {
      yaml += fmt::format("  - {{name: d{}, position: [{}, 0.0], reward: {}}}\n", j + 1,
                          -15 + 6 * j, 8 + 2 * j);
    }
    const hedge::Plan plan = BaselinePlan(hedge::ParseScenario(yaml));
    for (const auto layout :
         {hedge::RenderOptions::PlanLayout::kAuto, hedge::RenderOptions::PlanLayout::kSingle,
          hedge::RenderOptions::PlanLayout::kPerRobot}) {
      CAPTURE(static_cast<int>(layout));
      hedge::RenderOptions options;
      options.layout = layout;
      const auto canvas = hedge::internal::Canvas::Recording(options.width, options.height);
      hedge::internal::PlanLabels drawn;
      hedge::internal::DrawPlanFigure(*canvas, plan, options, &drawn);
      const bool per_robot = layout == hedge::RenderOptions::PlanLayout::kPerRobot ||
                             (layout == hedge::RenderOptions::PlanLayout::kAuto &&
                              n >= hedge::RenderOptions::kPerRobotFrom);
      REQUIRE(drawn.panels.size() == (per_robot ? static_cast<std::size_t>(n) : 1u));
      for (std::size_t p = 0; p < drawn.panels.size(); ++p) {
        const hedge::internal::PlanPanel& panel = drawn.panels[p];
        CHECK(panel.robot == (per_robot ? static_cast<int>(p) : -1));
        // The maps do not overlap, and each draws only its robot's segments.
        for (std::size_t q = p + 1; q < drawn.panels.size(); ++q) {
          CHECK_FALSE(panel.map.Overlaps(drawn.panels[q].map));
        }
        for (const hedge::internal::DrawnSegment& segment : panel.segments) {
          if (per_robot) CHECK(segment.robot == panel.robot);
        }
      }
    }
  }
}

// The measurement behind RenderOptions::kPerRobotFrom (docs/figures.md): at column size, how
// many route percentages and waypoint labels one map and one map per robot write, 2-6 robots.
// One map per robot must write at least one percentage at every count from kPerRobotFrom on.
TEST_CASE("RenderPlan: labels written at column size, one map against one per robot") {
  for (int n = 2; n <= 6; ++n) {
    std::string yaml = "checkpoints: [2.0, 4.0]\nrobots:\n";
    for (int i = 0; i < n; ++i) {
      yaml += fmt::format(
          "  - {{name: r{}, start: [{}, 12.0], survival: {{probability: {}, "
          "time: 6.0}}}}\n",
          i + 1, -15 + 6 * i, 0.5 + 0.08 * i);
    }
    yaml += "destinations:\n";
    for (int j = 0; j < n; ++j) {
      yaml += fmt::format("  - {{name: d{}, position: [{}, 0.0], reward: {}}}\n", j + 1,
                          -15 + 6 * j, 8 + 2 * j);
    }
    const hedge::Plan plan = hedge::Planner(QuickPlanner()).Solve(hedge::ParseScenario(yaml));
    std::string line = fmt::format("n = {}:", n);
    for (const auto layout :
         {hedge::RenderOptions::PlanLayout::kSingle, hedge::RenderOptions::PlanLayout::kPerRobot}) {
      hedge::RenderOptions options;
      options.width = 252;
      options.height = 180;
      options.font_scale = 0.5;
      options.title = "";
      options.layout = layout;
      const auto canvas = hedge::internal::Canvas::Recording(options.width, options.height);
      canvas->Scale(options.font_scale);
      hedge::internal::PlanLabels drawn;
      hedge::internal::DrawPlanFigure(*canvas, plan, options, &drawn);
      int routes = 0;
      int waypoints = 0;
      for (const hedge::internal::PlacedLabel& label : drawn.labels) {
        routes += label.arrow ? 1 : 0;
        waypoints += label.dot ? 1 : 0;
      }
      const bool single = layout == hedge::RenderOptions::PlanLayout::kSingle;
      line += fmt::format("  {}: {} of {} route %, {} Pj", single ? "one map" : "per robot", routes,
                          drawn.arrows.size(), waypoints);
      if (!single && n >= hedge::RenderOptions::kPerRobotFrom) CHECK(routes >= 1);
    }
    MESSAGE(line);
  }
}

TEST_CASE("RenderSweep: from 240 x 180 pt to the default, the map's names clear the waypoints") {
  for (const char* file : {"thesis_exp1.yaml", "thesis_fig14.yaml"}) {
    const hedge::Scenario scenario =
        hedge::LoadScenarioFile((fs::path(HEDGE_SCENARIO_DIR) / file).string());
    hedge::SweepSpec spec;
    spec.target = "r2";
    spec.range = {0.0, 1.0, 26};
    spec.jump_bisections = 0;
    const hedge::SweepResult sweep = hedge::RunSweep(scenario, spec, QuickPlanner());
    for (const FigureSize& size :
         {FigureSize{240, 180, 0.5}, FigureSize{252, 180, 0.5}, FigureSize{360, 270, 0.75},
          FigureSize{480, 360, 1.0}, FigureSize{900, 700, 1.0}}) {
      CAPTURE(file);
      CAPTURE(size.width);
      hedge::RenderOptions options;
      options.width = size.width;
      options.height = size.height;
      options.font_scale = size.font_scale;
      options.title = "";
      const auto canvas = hedge::internal::Canvas::Recording(size.width, size.height);
      canvas->Scale(size.font_scale);
      hedge::internal::SweepLabels drawn;
      hedge::internal::DrawSweepFigure(*canvas, sweep, options, &drawn);
      REQUIRE(drawn.names.size() >= static_cast<std::size_t>(scenario.num_destinations()));
      REQUIRE(drawn.dots.size() == sweep.points.size());
      for (const hedge::internal::SweepLabels::Name& name : drawn.names) {
        CAPTURE(name.text);
        // On the map, clear of every waypoint dot (a disc of dot_radius).
        CHECK(name.box.x >= drawn.map.x);
        CHECK(name.box.right() <= drawn.map.right());
        CHECK(name.box.y >= drawn.map.y);
        CHECK(name.box.bottom() <= drawn.map.bottom());
        for (const Eigen::Vector2d& dot : drawn.dots) {
          CHECK(BoxDistance(name.box, dot) > drawn.dot_radius);
        }
        // A destination's name nearer its own marker than any other destination's.
        if (name.text[0] != 'd') continue;
        const double own = BoxDistance(name.box, name.mark);
        for (const hedge::internal::SweepLabels::Name& other : drawn.names) {
          if (other.text[0] == 'd' && (other.mark - name.mark).norm() > 4.0) {
            CHECK(BoxDistance(name.box, other.mark) > own);
          }
        }
      }
    }
  }
}

TEST_CASE("RenderConvergence, RenderSweep, RenderSchedule: nothing leaves a 240 x 180 pt figure") {
  hedge::RenderOptions column;
  column.width = 240;
  column.height = 180;
  column.font_scale = 0.5;
  column.title = "";
  auto inside = [&](const hedge::internal::Canvas& canvas) {
    const hedge::internal::Rect ink = canvas.InkExtents();
    CHECK(ink.x >= -0.5);
    CHECK(ink.y >= -0.5);
    CHECK(ink.right() <= column.width + 0.5);
    CHECK(ink.bottom() <= column.height + 0.5);
  };
  // Eleven policies with long merged names, as `hedge compare` draws them (issue 21: their
  // legend ran off the bottom of a column figure).
  std::vector<hedge::ConvergenceSeries> series;
  for (int k = 0; k < 11; ++k) {
    series.push_back(
        SyntheticSeries(fmt::format("toward:r{}=d{} = committed:r{}=d{}", k, k + 1, k + 1, k),
                        0.4 + 0.1 * k, static_cast<unsigned>(k + 1)));
  }
  {
    const auto canvas = hedge::internal::Canvas::Recording(column.width, column.height);
    canvas->Scale(column.font_scale);
    hedge::internal::DrawConvergenceFigure(*canvas, series, column);
    inside(*canvas);
  }
  {
    // `hedge compare` on experiment 1: its 11 policies, 5 of them identical (one curve, one
    // entry). The legend in at most a quarter of the figure (issue 21: it took 45%; every size
    // and eleven long merged names: "every curve has its entry" below).
    const std::vector<hedge::ConvergenceSeries> compare = CompareSeries();
    const auto canvas = hedge::internal::Canvas::Recording(column.width, column.height);
    canvas->Scale(column.font_scale);
    hedge::internal::DrawnLegend legend;
    hedge::internal::DrawConvergenceFigure(*canvas, compare, column, &legend);
    inside(*canvas);
    CHECK(legend.box.w * legend.box.h <= 0.25 * canvas->width() * canvas->height());
    CHECK(legend.box.w * legend.box.h > 0);
  }
  const hedge::Scenario scenario =
      hedge::LoadScenarioFile((fs::path(HEDGE_SCENARIO_DIR) / "thesis_exp1.yaml").string());
  hedge::SweepSpec spec;
  spec.target = "r2";
  spec.range = {0.0, 1.0, 11};
  const hedge::SweepResult sweep = hedge::RunSweep(scenario, spec, QuickPlanner());
  REQUIRE(!sweep.jumps.empty());  // its label must stay on the panel too
  const auto canvas = hedge::internal::Canvas::Recording(column.width, column.height);
  canvas->Scale(column.font_scale);
  hedge::internal::DrawSweepFigure(*canvas, sweep, column);
  inside(*canvas);
  // The three schedule figures (issue 21: laid out in points, not the canvas' units, they were
  // drawn off the top of a column figure).
  const hedge::Scenario exp3 =
      hedge::LoadScenarioFile((fs::path(HEDGE_SCENARIO_DIR) / "thesis_exp3.yaml").string());
  const hedge::ScheduleOptimizer::Options search = QuickSchedule();
  hedge::ScheduleOptimizer::Options by_count = search;
  by_count.max_checkpoints = 3;
  hedge::ScheduleOptimizer::Options three = search;
  three.checkpoints = 3;
  const std::pair<hedge::ScheduleFigure, hedge::ScheduleOptimizer::Options> figures[] = {
      {hedge::ScheduleFigure::kLandscape, search},
      {hedge::ScheduleFigure::kValueByCount, by_count},
      {hedge::ScheduleFigure::kHeatMap, three}};
  for (const auto& [figure, options] : figures) {
    CAPTURE(hedge::ToString(figure));
    const hedge::ScheduleOptimizer::Result result =
        hedge::ScheduleOptimizer(options).Optimize(exp3);
    for (const std::optional<std::string>& title :
         {std::optional<std::string>(""), std::optional<std::string>()}) {
      hedge::RenderOptions titled = column;
      titled.title = title;
      const auto drawn = hedge::internal::Canvas::Recording(column.width, column.height);
      drawn->Scale(column.font_scale);
      hedge::internal::DrawScheduleFigure(*drawn, result, figure, titled);
      inside(*drawn);
      // and it fills the figure rather than a corner of it
      CHECK(drawn->InkExtents().w > 0.6 * column.width);
      CHECK(drawn->InkExtents().h > 0.6 * column.height);
    }
  }
}

TEST_CASE("RenderPlan: a geodetic scenario's legend names each start in latitude and longitude") {
  // scenarios/field_mdrs.yaml gives rover_a's start as [38.4064, -110.7919]; the plan works in
  // metres about the origin, and the legend writes the file's degrees back (the full legend,
  // with the starts, needs a large figure).
  const hedge::Plan plan = hedge::Planner().Solve(hedge::test::LoadShipped("field_mdrs.yaml"));
  hedge::internal::PlanLabels drawn;
  DrawRecorded(plan, FigureSize{1800, 1400, 1.0}, &drawn);
  const auto& labels = drawn.legend_labels;
  CAPTURE(labels.size());
  CHECK(std::any_of(labels.begin(), labels.end(), [](const std::string& label) {
    return label.rfind("rover_a: start (38.406400, -110.791900), λ = ", 0) == 0;
  }));
  for (const std::string& label : labels) {
    CAPTURE(label);
    CHECK(label.find("start (0, 0)") == std::string::npos);  // metres about the origin
  }
}

// Issue 21: every figure's legend explains what it draws in at most a quarter of the figure and
// stays on the canvas, from 240 x 180 pt to the default (the plan figures are held to it above).
// Read off the figures as drawn.
namespace {
const FigureSize kLegendSizes[] = {{240, 180, 0.5}, {252, 180, 0.5}, {360, 270, 0.75},
                                   {480, 360, 1.0}, {504, 300, 0.8}, {640, 480, 1.0},
                                   {900, 700, 1.0}};

hedge::RenderOptions SizedOptions(const FigureSize& size) {
  hedge::RenderOptions options;
  options.width = size.width;
  options.height = size.height;
  options.font_scale = size.font_scale;
  options.title = "";
  return options;
}

// The legend on the canvas (whose units are the layout's: W / S x H / S), in at most a quarter
// of it, and the figure's ink inside the canvas.
void CheckLegendRule(const hedge::internal::Canvas& canvas, const FigureSize& size,
                     const hedge::internal::DrawnLegend& legend) {
  const hedge::internal::Rect& box = legend.box;
  CHECK(box.w * box.h > 0);
  CHECK(box.x >= 0);
  CHECK(box.y >= 0);
  CHECK(box.right() <= canvas.width());
  CHECK(box.bottom() <= canvas.height());
  CHECK(box.w * box.h <= 0.25 * canvas.width() * canvas.height());
  const hedge::internal::Rect ink = canvas.InkExtents();
  CHECK(ink.x >= -0.5);
  CHECK(ink.y >= -0.5);
  CHECK(ink.right() <= size.width + 0.5);
  CHECK(ink.bottom() <= size.height + 0.5);
}

bool Explains(const hedge::internal::DrawnLegend& legend, std::string_view what) {
  return std::any_of(legend.labels.begin(), legend.labels.end(),
                     [&](const std::string& l) { return l.find(what) != std::string::npos; });
}
}  // namespace

TEST_CASE(
    "RenderSweep: from 240 x 180 pt to the default, the legend explains the map in a quarter") {
  struct Sweep {
    const char* file;
    hedge::SweepParameter parameter;
    const char* target;
    hedge::SweepRange range;
  };
  const Sweep sweeps[] = {
      {"thesis_exp1.yaml", hedge::SweepParameter::kSurvival, "r2", {0.0, 1.0, 11}},
      {"thesis_fig14.yaml", hedge::SweepParameter::kSurvival, "r2", {0.0, 1.0, 11}},
      {"more_destinations_than_robots.yaml", hedge::SweepParameter::kSurvival, "r2", {0.0, 1.0, 6}},
      {"thesis_exp2.yaml", hedge::SweepParameter::kReward, "d2", {10.0, 20.0, 6}}};
  for (const Sweep& one : sweeps) {
    const hedge::Scenario scenario =
        hedge::LoadScenarioFile((fs::path(HEDGE_SCENARIO_DIR) / one.file).string());
    hedge::SweepSpec spec;
    spec.parameter = one.parameter;
    spec.target = one.target;
    spec.range = one.range;
    spec.jump_bisections = 8;
    const hedge::SweepResult sweep = hedge::RunSweep(scenario, spec, QuickPlanner());
    for (const FigureSize& size : kLegendSizes) {
      CAPTURE(std::string(one.file));
      CAPTURE(size.width);
      const hedge::RenderOptions options = SizedOptions(size);
      const auto canvas = hedge::internal::Canvas::Recording(size.width, size.height);
      canvas->Scale(size.font_scale);
      hedge::internal::SweepLabels drawn;
      hedge::internal::DrawSweepFigure(*canvas, sweep, options, &drawn);
      CheckLegendRule(*canvas, size, drawn.legend);
      MESSAGE(std::string(one.file) << " at " << size.width << ": legend "
                                    << std::lround(100 * drawn.legend.box.w * drawn.legend.box.h /
                                                   (canvas->width() * canvas->height()))
                                    << "% of the figure");
      // What the map draws, each explained: the waypoints' colours, the reach circle, the
      // shading and its border (not in a reward sweep, which moves them), the jumps' arrows.
      CHECK(Explains(drawn.legend, "first waypoint"));
      CHECK(Explains(drawn.legend, "reach circle"));
      if (one.parameter != hedge::SweepParameter::kReward) {
        CHECK(Explains(drawn.legend, "no-failure pref"));
        if (scenario.num_destinations() == 2) CHECK(Explains(drawn.legend, "indifference"));
      }
      if (!sweep.jumps.empty()) CHECK(Explains(drawn.legend, "jump"));
    }
  }
}

TEST_CASE("RenderSchedule: from 240 x 180 pt to the default, the legend explains it in a quarter") {
  const hedge::Scenario exp3 =
      hedge::LoadScenarioFile((fs::path(HEDGE_SCENARIO_DIR) / "thesis_exp3.yaml").string());
  const hedge::ScheduleOptimizer::Options search = QuickSchedule();
  hedge::ScheduleOptimizer::Options by_count = search;
  by_count.max_checkpoints = 3;
  by_count.cost = 0.01;  // the net reward's curve and entry too
  hedge::ScheduleOptimizer::Options three = search;
  three.checkpoints = 3;
  struct Figure {
    hedge::ScheduleFigure figure;
    hedge::ScheduleOptimizer::Options options;
    std::vector<const char*> explained;
  };
  const Figure figures[] = {
      {hedge::ScheduleFigure::kLandscape, search, {"E*(τ1)", "best: τ1 ="}},
      {hedge::ScheduleFigure::kValueByCount, by_count, {"best schedule", "evenly spaced", "net"}},
      {hedge::ScheduleFigure::kHeatMap, three, {"E*"}}};
  for (const Figure& f : figures) {
    const hedge::ScheduleOptimizer::Result result =
        hedge::ScheduleOptimizer(f.options).Optimize(exp3);
    for (const FigureSize& size : kLegendSizes) {
      for (const std::optional<std::string>& title :
           {std::optional<std::string>(""), std::optional<std::string>("a title")}) {
        CAPTURE(hedge::ToString(f.figure));
        CAPTURE(size.width);
        CAPTURE(title->size());
        hedge::RenderOptions options = SizedOptions(size);
        options.title = title;
        const auto canvas = hedge::internal::Canvas::Recording(size.width, size.height);
        canvas->Scale(size.font_scale);
        hedge::internal::DrawnLegend legend;
        hedge::internal::DrawScheduleFigure(*canvas, result, f.figure, options, &legend);
        CheckLegendRule(*canvas, size, legend);
        for (const char* what : f.explained) {
          CAPTURE(what);
          CHECK(Explains(legend, what));
        }
      }
    }
  }
}

TEST_CASE(
    "RenderConvergence: from 240 x 180 pt to the default, every curve has its entry in a quarter "
    "of the figure, eleven long names too") {
  // Eleven curves with long merged names, each two identical policies (issue 21: at column
  // size their legend took more than a quarter), and `hedge compare`'s eleven policies on
  // experiment 1, five of them one curve.
  std::vector<hedge::ConvergenceSeries> merged_names;
  for (int k = 0; k < 11; ++k) {
    const hedge::ConvergenceSeries one = SyntheticSeries(
        fmt::format("toward:r{}=d{}", k, k + 1), 0.4 + 0.1 * k, static_cast<unsigned>(k + 1));
    merged_names.push_back(one);
    merged_names.push_back(one);
    merged_names.back().label = fmt::format("committed:r{}=d{}", k + 1, k);
  }
  std::vector<hedge::ConvergenceSeries> compare = CompareSeries();
  // The curves drawn, each with the policies it stands for (identical ones are one curve).
  auto curves = [](const std::vector<hedge::ConvergenceSeries>& series) {
    std::vector<std::vector<std::string>> out;
    std::vector<const hedge::ConvergenceSeries*> firsts;
    for (const hedge::ConvergenceSeries& one : series) {
      const auto same = std::find_if(firsts.begin(), firsts.end(), [&](const auto* f) {
        return f->points == one.points && f->exact == one.exact;
      });
      if (same == firsts.end()) {
        firsts.push_back(&one);
        out.push_back({one.label});
      } else {
        out[same - firsts.begin()].push_back(one.label);
      }
    }
    return out;
  };
  for (const auto* set : {&merged_names, &compare}) {
    const std::vector<std::vector<std::string>> drawn_curves = curves(*set);
    for (const FigureSize& size : kLegendSizes) {
      CAPTURE(set->front().label);
      CAPTURE(size.width);
      const auto canvas = hedge::internal::Canvas::Recording(size.width, size.height);
      canvas->Scale(size.font_scale);
      hedge::internal::DrawnLegend legend;
      hedge::internal::DrawConvergenceFigure(*canvas, *set, SizedOptions(size), &legend);
      CheckLegendRule(*canvas, size, legend);
      MESSAGE(set->front().label << " at " << size.width << ": legend "
                                 << std::lround(100 * legend.box.w * legend.box.h /
                                                (canvas->width() * canvas->height()))
                                 << "% of the figure, entry 1: " << legend.labels.front());
      // One entry per curve, in the curves' order, naming its first policy in full; and, when
      // it stands for more, saying how many (the full list when there is room).
      REQUIRE(legend.labels.size() == drawn_curves.size());
      for (std::size_t k = 0; k < drawn_curves.size(); ++k) {
        const std::string& label = legend.labels[k];
        CAPTURE(label);
        const std::vector<std::string>& policies = drawn_curves[k];
        // The label's first name, exactly: "toward:r1=d1" must not pass as "toward:r1=d10".
        CHECK(label.rfind(policies.front(), 0) == 0);
        CHECK((label.size() == policies.front().size() ||
               std::string(" :(").find(label[policies.front().size()]) != std::string::npos));
        if (policies.size() > 1) {
          const bool all_named = std::all_of(policies.begin(), policies.end(), [&](const auto& p) {
            return label.find(p) != std::string::npos;
          });
          const bool counted =
              label.find(fmt::format("+{}", policies.size() - 1)) != std::string::npos;
          CHECK((all_named || counted));
        }
      }
    }
  }
}

// How much of the route arrows a reader can follow: their drawn length (canvas units) that is
// more than 4 units (a line's width and a gap) from every other robot's arrow on the same map.
double ClearRouteLength(const hedge::internal::PlanLabels& drawn) {
  double clear = 0.0;
  for (const hedge::internal::PlanPanel& panel : drawn.panels) {
    if (panel.arrow_robots.size() != panel.arrows.size()) {
      FAIL_CHECK("each arrow needs its robot");
      continue;
    }
    for (std::size_t k = 0; k < panel.arrows.size(); ++k) {
      const auto& [a, b] = panel.arrows[k];
      const int steps = std::max(1, static_cast<int>((b - a).norm()));
      const double step = (b - a).norm() / steps;
      for (int s = 0; s < steps; ++s) {
        const Eigen::Vector2d p = a + (s + 0.5) / steps * (b - a);
        bool apart = true;
        for (std::size_t o = 0; o < panel.arrows.size() && apart; ++o) {
          if (panel.arrow_robots[o] == panel.arrow_robots[k]) continue;
          apart = PointToSegment(p, panel.arrows[o].first, panel.arrows[o].second) > 4.0;
        }
        if (apart) clear += step;
      }
    }
  }
  return clear;
}

// The measurement behind RenderOptions::kPerRobotFrom (docs/figures.md): over random scenarios
// of n = 3-8 robots (starts and destinations uniform in a 20 x 20 square, 2-n destinations,
// rewards 5-20, survival 0.4-0.95 at t = 6, checkpoints 2 and 4), one map against one map per
// robot at column, two-column and default size, read off the figures as drawn:
// - the route arrows' length clear of other robots' arrows (ClearRouteLength): one map draws
//   them longer, per robot none crosses another robot's;
// - the share of the wanted labels written (a percentage on every arrow, a Pj at every waypoint
//   of each robot's most probable branch).
// Per robot is the default from the first n from which its clear length is at least one map's
// at every size, up to 8; if there is none, from the first n whose robot colours repeat.
// Minutes long: skipped in render_test, run by its own ctest entry (render_threshold_test).
TEST_CASE("RenderPlan: the per-robot threshold is where per-robot maps show more clear route" *
          doctest::skip()) {
  constexpr int kScenarios = 8;
  const FigureSize sizes[] = {{252, 180, 0.5}, {504, 300, 0.8}, {900, 700, 1.0}};
  std::mt19937 rng(2026);
  std::uniform_real_distribution<double> coordinate(-10.0, 10.0);
  std::uniform_real_distribution<double> reward(5.0, 20.0);
  std::uniform_real_distribution<double> survival(0.4, 0.95);
  // [n][size][layout]: clear route length and labels written; [n][size]: labels wanted.
  std::map<int, std::array<std::array<double, 2>, 3>> clear;
  std::map<int, std::array<std::array<double, 2>, 3>> written;
  std::map<int, std::array<double, 3>> wanted;
  for (int n = 3; n <= 8; ++n) {
    for (int r = 0; r < kScenarios; ++r) {
      const int m = std::uniform_int_distribution<int>(2, n)(rng);
      std::string yaml = fmt::format("name: random{}\ncheckpoints: [2.0, 4.0]\nrobots:\n", r);
      for (int i = 0; i < n; ++i) {
        yaml += fmt::format(
            "  - {{name: r{}, start: [{:.2f}, {:.2f}], survival: {{probability: {:.2f}, time: "
            "6.0}}}}\n",
            i + 1, coordinate(rng), coordinate(rng), survival(rng));
      }
      yaml += "destinations:\n";
      for (int j = 0; j < m; ++j) {
        yaml += fmt::format("  - {{name: d{}, position: [{:.2f}, {:.2f}], reward: {:.1f}}}\n",
                            j + 1, coordinate(rng), coordinate(rng), reward(rng));
      }
      const hedge::Plan plan = hedge::Planner(QuickPlanner()).Solve(hedge::ParseScenario(yaml));
      // Each robot's most probable branch: from the root the most probable decision child in
      // which it is alive (and not sent to finish), as far as it goes.
      int waypoints = 0;
      for (int i = 0; i < n; ++i) {
        for (int id = 0; id >= 0 && plan.tree.node(id).kind == hedge::NodeKind::kDecision &&
                         hedge::Contains(plan.tree.node(id).alive, i) &&
                         plan.tree.FinishDestination(id, i) < 0;) {
          ++waypoints;
          const hedge::BeliefNode& node = plan.tree.node(id);
          int best = -1;
          for (int c = node.first_child; c < node.first_child + node.num_children; ++c) {
            const hedge::BeliefNode& child = plan.tree.node(c);
            if (child.kind != hedge::NodeKind::kDecision || !hedge::Contains(child.alive, i)) {
              continue;
            }
            if (best < 0 || child.probability > plan.tree.node(best).probability) best = c;
          }
          id = best;
        }
      }
      for (std::size_t z = 0; z < 3; ++z) {
        for (int layout = 0; layout < 2; ++layout) {
          hedge::RenderOptions options = SizedOptions(sizes[z]);
          options.layout = layout == 0 ? hedge::RenderOptions::PlanLayout::kSingle
                                       : hedge::RenderOptions::PlanLayout::kPerRobot;
          const auto canvas = hedge::internal::Canvas::Recording(sizes[z].width, sizes[z].height);
          canvas->Scale(sizes[z].font_scale);
          hedge::internal::PlanLabels drawn;
          hedge::internal::DrawPlanFigure(*canvas, plan, options, &drawn);
          int labels = 0;
          for (const hedge::internal::PlacedLabel& label : drawn.labels) {
            labels += (label.arrow || label.dot) ? 1 : 0;
          }
          written[n][z][layout] += labels;
          clear[n][z][layout] += ClearRouteLength(drawn) / kScenarios;
          if (layout == 0) wanted[n][z] += static_cast<double>(drawn.arrows.size()) + waypoints;
        }
      }
    }
  }
  int threshold = 0;  // the first n from which per robot shows at least as much, up to 8
  for (int n = 3; n <= 8; ++n) {
    std::string line = fmt::format("n = {}: one map / per robot:", n);
    bool per_robot_as_good = true;
    for (std::size_t z = 0; z < 3; ++z) {
      line +=
          fmt::format("  {}x{}: clear route {:.0f} / {:.0f}, labels {:.0f}% / {:.0f}%;",
                      sizes[z].width, sizes[z].height, clear[n][z][0], clear[n][z][1],
                      100 * written[n][z][0] / wanted[n][z], 100 * written[n][z][1] / wanted[n][z]);
      per_robot_as_good = per_robot_as_good && clear[n][z][1] >= clear[n][z][0];
    }
    MESSAGE(line);
    if (!per_robot_as_good) {
      threshold = 0;
    } else if (threshold == 0) {
      threshold = n;
    }
  }
  MESSAGE("per robot shows at least as much clear route at every size from n = " << threshold);
  // None up to 8: then per robot from the first count whose robots one map cannot tell apart,
  // when the robot colours repeat.
  int colours = 1;
  while (!(hedge::internal::RobotColor(colours).r == hedge::internal::RobotColor(0).r &&
           hedge::internal::RobotColor(colours).g == hedge::internal::RobotColor(0).g &&
           hedge::internal::RobotColor(colours).b == hedge::internal::RobotColor(0).b)) {
    ++colours;
  }
  CHECK(hedge::RenderOptions::kPerRobotFrom == (threshold > 0 ? threshold : colours + 1));
}

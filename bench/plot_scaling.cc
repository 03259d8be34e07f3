// Draws docs/benchmarks.md's log-log figure from Google Benchmark's JSON output:
//   build/bench/hedge_bench --benchmark_filter='BM_Plan' --benchmark_format=json > out.json
//   build/bench/plot_scaling out.json docs/scaling.png
// Left: solve time against k (two robots); right: against the number of tree nodes, two
// robots and (when present) BM_PlanManyRobots' three to five. A dashed line of slope 1
// through the first point shows what linear scaling would be.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include <cairo.h>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

namespace {

struct Point {
  double x, y;
};

struct Series {
  std::vector<Point> data;  // sorted by x
  double r, g, b;
  std::string label;
  bool connect = true;  // a line through the points, else points only
};

void Panel(cairo_t* cr, double left, double top, double w, double h,
           const std::vector<Series>& series, const std::string& x_label) {
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  for (const Series& line : series) {
    for (const Point& p : line.data) {
      x0 = std::min(x0, p.x), x1 = std::max(x1, p.x), y0 = std::min(y0, p.y),
      y1 = std::max(y1, p.y);
    }
  }
  const double lx0 = std::floor(std::log10(x0)), lx1 = std::ceil(std::log10(x1));
  const double ly0 = std::floor(std::log10(y0)), ly1 = std::ceil(std::log10(y1 * 1.01));
  auto sx = [&](double x) { return left + w * (std::log10(x) - lx0) / std::max(lx1 - lx0, 1.0); };
  auto sy = [&](double y) {
    return top + h - h * (std::log10(y) - ly0) / std::max(ly1 - ly0, 1.0);
  };
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_line_width(cr, 1.0);
  cairo_rectangle(cr, left, top, w, h);
  cairo_stroke(cr);
  cairo_set_font_size(cr, 12);
  for (double e = lx0; e <= lx1; ++e) {
    const std::string label = fmt::format("1e{}", e);
    cairo_move_to(cr, sx(std::pow(10, e)) - 12, top + h + 16);
    cairo_show_text(cr, label.c_str());
  }
  for (double e = ly0; e <= ly1; ++e) {
    const std::string label = fmt::format("1e{} ms", e);
    cairo_move_to(cr, left - 62, sy(std::pow(10, e)) + 4);
    cairo_show_text(cr, label.c_str());
    cairo_set_source_rgba(cr, 0, 0, 0, 0.15);
    cairo_move_to(cr, left, sy(std::pow(10, e)));
    cairo_line_to(cr, left + w, sy(std::pow(10, e)));
    cairo_stroke(cr);
    cairo_set_source_rgb(cr, 0, 0, 0);
  }
  cairo_set_font_size(cr, 13);
  cairo_text_extents_t extents;
  cairo_text_extents(cr, x_label.c_str(), &extents);
  cairo_move_to(cr, left + (w - extents.width) / 2, top + h + 36);
  cairo_show_text(cr, x_label.c_str());
  // Slope-1 reference through the first series' first point.
  const std::vector<Point>& first = series.front().data;
  cairo_set_source_rgba(cr, 0.4, 0.4, 0.4, 0.9);
  const double dashes[] = {5.0, 4.0};
  cairo_set_dash(cr, dashes, 2, 0);
  cairo_move_to(cr, sx(first.front().x), sy(first.front().y));
  cairo_line_to(cr, sx(x1), sy(first.front().y * x1 / first.front().x));
  cairo_stroke(cr);
  cairo_set_dash(cr, nullptr, 0, 0);
  double legend_y = top + 18;
  for (const Series& line : series) {
    cairo_set_source_rgb(cr, line.r, line.g, line.b);
    cairo_set_line_width(cr, 2.0);
    for (std::size_t i = 0; line.connect && i < line.data.size(); ++i) {
      (i == 0 ? cairo_move_to : cairo_line_to)(cr, sx(line.data[i].x), sy(line.data[i].y));
    }
    cairo_stroke(cr);
    for (const Point& p : line.data) {
      cairo_arc(cr, sx(p.x), sy(p.y), 3.5, 0, 2 * M_PI);
      cairo_fill(cr);
    }
    if (series.size() > 1) {
      cairo_set_font_size(cr, 12);
      cairo_move_to(cr, left + 10, legend_y);
      cairo_show_text(cr, line.label.c_str());
      legend_y += 16;
    }
  }
}

double Milliseconds(const nlohmann::json& b) {
  const std::string unit = b.value("time_unit", "ns");
  const double t = b.at("real_time").get<double>();
  return t * (unit == "ms" ? 1.0 : unit == "us" ? 1e-3 : unit == "s" ? 1e3 : 1e-6);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: plot_scaling BENCHMARK.json OUT.png\n");
    return 2;
  }
  std::ifstream in(argv[1]);
  if (!in) {
    std::fprintf(stderr, "error: cannot read '%s'\n", argv[1]);
    return 1;
  }
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s: %s\n", argv[1], e.what());
    return 1;
  }
  std::vector<Point> by_k, by_nodes, many_by_nodes, horizon10, exhaustive;
  for (const auto& b : j.at("benchmarks")) {
    // With --benchmark_repetitions, plot the medians only.
    if (b.value("run_type", "") == "aggregate" && b.value("aggregate_name", "") != "median")
      continue;
    const std::string name = b.at("name");
    if (name.rfind("BM_PlanManyRobots/", 0) == 0 && name.rfind("BM_PlanManyRobots/2/", 0) != 0) {
      many_by_nodes.push_back({b.at("tree_nodes").get<double>(), Milliseconds(b)});
    }
    // Issue 12's case with the bounded and the old exhaustive lone-survivor search.
    for (auto [prefix, series] : {std::pair{"BM_PlanFig14Horizon10/", &horizon10},
                                  std::pair{"BM_PlanFig14Horizon10Exhaustive/", &exhaustive}}) {
      if (name.rfind(prefix, 0) == 0) {
        series->push_back({std::stod(name.substr(std::string(prefix).size())), Milliseconds(b)});
      }
    }
    if (name.rfind("BM_PlanTwoRobots/", 0) != 0) continue;
    const double k = std::stod(name.substr(std::string("BM_PlanTwoRobots/").size()));
    by_k.push_back({k, Milliseconds(b)});
    by_nodes.push_back({b.at("tree_nodes").get<double>(), Milliseconds(b)});
  }
  std::sort(many_by_nodes.begin(), many_by_nodes.end(),
            [](const Point& a, const Point& b) { return a.x < b.x; });
  if (by_k.size() < 2) {
    std::fprintf(stderr, "error: %s has fewer than two BM_PlanTwoRobots results\n", argv[1]);
    return 1;
  }
  const int width = 1000, height = 430;
  cairo_surface_t* surface = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, width, height);
  cairo_t* cr = cairo_create(surface);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_font_size(cr, 16);
  cairo_move_to(cr, 80, 26);
  cairo_show_text(cr, "hedge plan: solve time (wall), log-log; dashed = slope 1");
  std::vector<Series> left = {{by_k, 0.0, 0.35, 0.75, "two robots (Fig. 14 setup)"}};
  auto by_x = [](const Point& a, const Point& b) { return a.x < b.x; };
  std::sort(horizon10.begin(), horizon10.end(), by_x);
  std::sort(exhaustive.begin(), exhaustive.end(), by_x);
  if (!horizon10.empty()) left.push_back({horizon10, 0.1, 0.6, 0.2, "horizon 10, bounded search"});
  if (!exhaustive.empty())
    left.push_back({exhaustive, 0.8, 0.1, 0.1, "horizon 10, old exhaustive"});
  Panel(cr, 80, 50, 370, 320, left, "checkpoints k (two robots, Fig. 14 setup)");
  std::vector<Series> right = {{by_nodes, 0.0, 0.35, 0.75, "two robots, k = 1..1024"}};
  if (!many_by_nodes.empty()) {
    right.push_back({many_by_nodes, 0.8, 0.3, 0.1, "3 to 5 robots, k = 1..6", false});
  }
  Panel(cr, 590, 50, 370, 320, right, "belief-tree nodes");
  const cairo_status_t status = cairo_surface_write_to_png(surface, argv[2]);
  cairo_destroy(cr);
  cairo_surface_destroy(surface);
  if (status != CAIRO_STATUS_SUCCESS) {
    std::fprintf(stderr, "error: cannot write '%s': %s\n", argv[2], cairo_status_to_string(status));
    return 1;
  }
  return 0;
}

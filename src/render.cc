#include "hedge/render.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <optional>
#include <stdexcept>

#include "canvas.h"
#include "hedge/io/atomic_file.h"
#include "render_internal.h"

namespace hedge {
namespace {

using internal::Axes;
using internal::Canvas;
using internal::Color;
using internal::HAlign;
using internal::kLabelFont;
using internal::kTickFont;
using internal::kTitleFont;
using internal::LabelPlacer;
using internal::LegendEntry;
using internal::Rect;
using internal::VAlign;

const Color kInk{0.12, 0.12, 0.12};
const Color kMuted{0.35, 0.35, 0.35};
// Region tints of Figure 13: purple where a lone robot prefers d1, green where it prefers d2.
const Color kFirstRegion = internal::HexColor("#8e6bbf", 0.16);
const Color kSecondRegion = internal::HexColor("#4caf50", 0.16);

void ThrowUnlessValid(const RenderOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("RenderOptions: " + why);
}

// "25.0%", "22.61%": two decimals, the second dropped when it is zero (the thesis' style).
std::string Percent(double probability) {
  std::string text = fmt::format("{:.2f}", 100.0 * probability);
  if (text.back() == '0') text.pop_back();
  return text + "%";
}

std::string Trimmed(double value) { return fmt::format("{:.4g}", value); }

void StrokeLine(const Canvas& canvas, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  cairo_move_to(canvas.cr(), a.x(), a.y());
  cairo_line_to(canvas.cr(), b.x(), b.y());
  cairo_stroke(canvas.cr());
}

void FillCircle(const Canvas& canvas, const Eigen::Vector2d& c, double radius, const Color& fill,
                const Color& outline, double outline_width) {
  cairo_t* cr = canvas.cr();
  cairo_new_sub_path(cr);
  cairo_arc(cr, c.x(), c.y(), radius, 0, 2 * std::numbers::pi);
  canvas.SetColor(fill);
  if (outline_width > 0) {
    cairo_fill_preserve(cr);
    cairo_set_line_width(cr, outline_width);
    canvas.SetColor(outline);
    cairo_stroke(cr);
  } else {
    cairo_fill(cr);
  }
}

void DrawDestinationMarker(const Canvas& canvas, const Eigen::Vector2d& c, double half) {
  cairo_t* cr = canvas.cr();
  cairo_rectangle(cr, c.x() - half, c.y() - half, 2 * half, 2 * half);
  canvas.SetColor(kInk);
  cairo_fill_preserve(cr);
  cairo_set_line_width(cr, 1.5);
  canvas.SetColor(Color{1, 1, 1});
  cairo_stroke(cr);
}

// Candidate label boxes for the segment a -> b (pixels), nearest the start first (a route is
// known by where it leaves from): centred on the line, so that the label interrupts its own
// dashes, else beside it, offset along its normal.
std::vector<Rect> AlongSegment(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double w,
                               double h) {
  std::vector<Rect> candidates;
  const Eigen::Vector2d d = b - a;
  const double length = d.norm();
  if (!(length > 0)) return {{a.x() - w / 2, a.y() - h / 2, w, h}};
  const Eigen::Vector2d u = d / length;
  const Eigen::Vector2d n(-u.y(), u.x());
  // Far enough from the start that the box clears the waypoint marker.
  const double clear = std::abs(u.x()) * w / 2 + std::abs(u.y()) * h / 2 + 6;
  const double offset = std::abs(n.x()) * w / 2 + std::abs(n.y()) * h / 2 + 3;
  for (double along : {0.0, 15.0, 30.0, 50.0, 75.0, 105.0, 140.0, 180.0}) {
    for (double side : {0.0, 1.0, -1.0}) {
      const double s = std::min(clear + along, 0.75 * length);
      const Eigen::Vector2d c = a + s * u + side * offset * n;
      candidates.push_back({c.x() - w / 2, c.y() - h / 2, w, h});
    }
  }
  return candidates;
}

double DistanceToSegment(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                         const Eigen::Vector2d& b) {
  const Eigen::Vector2d d = b - a;
  const double length_sq = d.squaredNorm();
  const double t = length_sq > 0 ? std::clamp((p - a).dot(d) / length_sq, 0.0, 1.0) : 0.0;
  return (p - (a + t * d)).norm();
}

// Candidate boxes around a point (pixels), `gap` away.
std::vector<Rect> AroundPoint(const Eigen::Vector2d& p, double w, double h, double gap) {
  std::vector<Rect> candidates;
  const double dirs[8][2] = {{-1, -1}, {1, -1}, {-1, 1}, {1, 1}, {0, -1}, {0, 1}, {-1, 0}, {1, 0}};
  for (const auto& dir : dirs) {
    const double cx = p.x() + dir[0] * (w / 2 + gap);
    const double cy = p.y() + dir[1] * (h / 2 + gap);
    candidates.push_back({cx - w / 2, cy - h / 2, w, h});
  }
  return candidates;
}

// ----- The reward hyperbola (thesis eq. (17)) ------------------------------------------------

// Shades where a lone robot prefers each destination (internal::SecondDestinationRegion) over
// the axes, with the boundary curve.
void DrawHyperbola(const Canvas& canvas, const Axes& axes, const Scenario& scenario) {
  const double speed = scenario.robots.empty() ? 1.0 : scenario.robots[0].speed;
  const Eigen::Vector2d centre((axes.x_min + axes.x_max) / 2, (axes.y_min + axes.y_max) / 2);
  const double radius =
      Eigen::Vector2d(axes.x_max - axes.x_min, axes.y_max - axes.y_min).norm() / 2;
  const internal::PreferenceRegion region =
      internal::SecondDestinationRegion(scenario, speed, centre, radius);
  using Kind = internal::PreferenceRegion::Kind;
  cairo_t* cr = canvas.cr();
  cairo_save(cr);
  cairo_rectangle(cr, axes.area.x, axes.area.y, axes.area.w, axes.area.h);
  cairo_clip(cr);
  canvas.SetColor(region.kind == Kind::kSecondEverywhere ? kSecondRegion : kFirstRegion);
  cairo_paint(cr);
  if (region.kind != Kind::kSplit) {
    cairo_restore(cr);
    return;
  }
  auto trace = [&](const std::vector<Eigen::Vector2d>& points) {
    for (const Eigen::Vector2d& p : points) {
      const Eigen::Vector2d s = axes.ToScreen(p);
      cairo_line_to(cr, s.x(), s.y());
    }
  };
  // The d2 region over white, so that its tint does not mix with d1's.
  cairo_new_path(cr);
  trace(region.boundary);
  trace(region.far_side);
  cairo_close_path(cr);
  canvas.SetColor(Color{1, 1, 1});
  cairo_fill_preserve(cr);
  canvas.SetColor(kSecondRegion);
  cairo_fill(cr);
  cairo_new_path(cr);
  trace(region.boundary);
  const double dash[] = {7.0, 4.0};
  cairo_set_dash(cr, dash, 2, 0);
  cairo_set_line_width(cr, 1.3);
  canvas.SetColor(Color{0.3, 0.3, 0.3, 0.8});
  cairo_stroke(cr);
  cairo_restore(cr);
}

std::vector<LegendEntry> HyperbolaLegend(const Scenario& scenario) {
  const std::string& n1 = scenario.destinations[0].name;
  const std::string& n2 = scenario.destinations[1].name;
  auto swatch = [](Color tint) {
    return [tint](const Canvas& canvas, double x, double y) {
      cairo_rectangle(canvas.cr(), x, y, 28, 14);
      canvas.SetColor(Color{1, 1, 1});
      cairo_fill_preserve(canvas.cr());
      canvas.SetColor(tint.WithAlpha(tint.a * 1.6));
      cairo_fill(canvas.cr());
    };
  };
  std::string speed_note;
  for (const Robot& robot : scenario.robots) {
    if (robot.speed != scenario.robots.front().speed) {
      speed_note = fmt::format(" at {}'s speed", scenario.robots.front().name);
    }
  }
  return {
      {swatch(kFirstRegion), fmt::format("lone robot prefers {}{}", n1, speed_note)},
      {swatch(kSecondRegion), fmt::format("lone robot prefers {}{}", n2, speed_note)},
      {[](const Canvas& canvas, double x, double y) {
         const double dash[] = {7.0, 4.0};
         cairo_set_dash(canvas.cr(), dash, 2, 0);
         cairo_set_line_width(canvas.cr(), 1.3);
         canvas.SetColor(Color{0.3, 0.3, 0.3, 0.8});
         StrokeLine(canvas, {x, y + 7}, {x + 28, y + 7});
       },
       fmt::format("indifference, eq. (17): |{0}−q| − |{1}−q| = v(M({0}) − M({1}))/c", n2, n1)},
  };
}

// ----- The plan figure ------------------------------------------------------------------------

// A route drawn once: routes that share robot, start and destination are one arrow.
struct DrawnRoute {
  int robot = -1;
  int destination = -1;
  Eigen::Vector2d from = Eigen::Vector2d::Zero();
  double completion_probability = 0.0;
};

std::vector<DrawnRoute> MergedRoutes(const Plan& plan) {
  std::vector<DrawnRoute> routes;
  for (const Outcome& outcome : plan.evaluation.outcomes) {
    for (const Route& route : outcome.routes) {
      const Eigen::Vector2d from =
          PositionAt(plan.scenario, plan.tree, plan.policy, outcome.node, route.robot);
      auto same = std::find_if(routes.begin(), routes.end(), [&](const DrawnRoute& r) {
        return r.robot == route.robot && r.destination == route.destination &&
               (r.from - from).norm() <= 1e-9 * (1 + from.norm());
      });
      if (same != routes.end()) {
        same->completion_probability += route.completion_probability;
      } else {
        routes.push_back({route.robot, route.destination, from, route.completion_probability});
      }
    }
  }
  return routes;
}

// Per robot, the decision nodes of its most probable branch: from the root, always the most
// probable child in which it is still alive and deciding.
std::vector<std::vector<int>> MostProbableBranches(const Plan& plan) {
  const BeliefTree& tree = plan.tree;
  std::vector<std::vector<int>> branches(plan.scenario.num_robots());
  if (tree.num_nodes() == 0 || tree.node(0).kind != NodeKind::kDecision) return branches;
  for (int i = 0; i < plan.scenario.num_robots(); ++i) {
    int id = 0;
    while (id >= 0 && tree.node(id).kind == NodeKind::kDecision &&
           Contains(tree.node(id).alive, i) && tree.FinishDestination(id, i) < 0) {
      branches[i].push_back(id);
      const BeliefNode& node = tree.node(id);
      int best = -1;
      for (int c = node.first_child; c < node.first_child + node.num_children; ++c) {
        const BeliefNode& child = tree.node(c);
        if (child.kind != NodeKind::kDecision || !Contains(child.alive, i)) continue;
        if (best < 0 || child.probability > tree.node(best).probability) best = c;
      }
      id = best;
    }
  }
  return branches;
}

void DrawTitle(const Canvas& canvas, const std::string& title, const std::string& subtitle) {
  canvas.DrawText(title, canvas.width() / 2.0, 12, kTitleFont, kInk, HAlign::kCenter, VAlign::kTop,
                  true);
  if (!subtitle.empty()) {
    canvas.DrawText(subtitle, canvas.width() / 2.0, 36, kLabelFont, kMuted, HAlign::kCenter,
                    VAlign::kTop);
  }
}

std::string PlanSubtitle(const Scenario& s) {
  std::vector<std::string> checkpoints;
  for (double t : s.checkpoints) checkpoints.push_back(Trimmed(t));
  std::string survival;
  if (!s.checkpoints.empty()) {
    for (int i = 0; i < s.num_robots(); ++i) {
      survival += fmt::format("{}{} {}", survival.empty() ? "" : ", ", s.robots[i].name,
                              Percent(s.SurvivalProbability(i, 0, s.num_checkpoints())));
    }
    survival = fmt::format("  ·  alive at τ = {}: {}", Trimmed(s.checkpoints.back()), survival);
  }
  return fmt::format("checkpoints τ = {}  ·  time cost c = {}{}",
                     checkpoints.empty() ? "none" : fmt::format("{}", fmt::join(checkpoints, ", ")),
                     Trimmed(s.time_cost), survival);
}

std::vector<LegendEntry> PlanLegend(const Plan& plan, const RenderOptions& options, bool hyperbola,
                                    bool has_branches) {
  const Scenario& s = plan.scenario;
  const BeliefTree& tree = plan.tree;
  std::vector<LegendEntry> legend;
  for (int i = 0; i < s.num_robots(); ++i) {
    const Robot& robot = s.robots[i];
    legend.push_back(
        {[i](const Canvas& c, double x, double y) {
           FillCircle(c, {x + 14, y + 7}, 6.5, internal::RobotColor(i), kInk, 1.2);
         },
         fmt::format("{}: start ({}, {}), λ = {}", robot.name, Trimmed(robot.start.x()),
                     Trimmed(robot.start.y()), Trimmed(robot.failure_rate))});
  }
  legend.push_back({[](const Canvas& c, double x, double y) {
                      DrawDestinationMarker(c, {x + 14, y + 7}, 6);
                    },
                    "destination, reward M"});
  if (tree.num_decision_nodes() > 0) {
    legend.push_back({[](const Canvas& c, double x, double y) {
                        cairo_set_line_cap(c.cr(), CAIRO_LINE_CAP_ROUND);
                        cairo_set_line_width(c.cr(), 4.5);
                        c.SetColor(kInk);
                        StrokeLine(c, {x + 2, y + 7}, {x + 12, y + 7});
                        cairo_set_line_width(c.cr(), 1.5);
                        c.SetColor(kInk.WithAlpha(0.45));
                        StrokeLine(c, {x + 17, y + 7}, {x + 27, y + 7});
                      },
                      "waypoint path; thicker = more probable knowledge state"});
  }
  if (has_branches) {
    legend.push_back({[](const Canvas& c, double x, double y) {
                        FillCircle(c, {x + 14, y + 7}, 4, kInk, Color{1, 1, 1}, 1.0);
                      },
                      "Pj: waypoint at checkpoint j+1 (most probable branch)"});
  }
  if (options.show_reach_circles && tree.num_decision_nodes() > 0) {
    legend.push_back({[](const Canvas& c, double x, double y) {
                        cairo_arc(c.cr(), x + 14, y + 7, 6.5, 0, 2 * std::numbers::pi);
                        cairo_set_line_width(c.cr(), 1.0);
                        c.SetColor(kInk.WithAlpha(0.5));
                        cairo_stroke(c.cr());
                      },
                      "reach circle until the next checkpoint"});
  }
  legend.push_back({[](const Canvas& c, double x, double y) {
                      const double dash[] = {6.0, 4.0};
                      cairo_set_dash(c.cr(), dash, 2, 0);
                      cairo_set_line_width(c.cr(), 1.5);
                      c.SetColor(kInk);
                      StrokeLine(c, {x, y + 7}, {x + 20, y + 7});
                      cairo_set_dash(c.cr(), nullptr, 0, 0);
                      internal::DrawArrowHead(c, {x + 28, y + 7}, {1, 0}, 9, kInk);
                    },
                    "route at an outcome; % = chance it is completed and reported"});
  if (!plan.evaluation.finishes.empty()) {
    legend.push_back({[](const Canvas& c, double x, double y) {
                        cairo_set_line_width(c.cr(), 2.5);
                        c.SetColor(kInk);
                        StrokeLine(c, {x, y + 7}, {x + 20, y + 7});
                        internal::DrawArrowHead(c, {x + 28, y + 7}, {1, 0}, 9, kInk);
                      },
                      "sent to finish before the next checkpoint"});
  }
  if (hyperbola) {
    for (LegendEntry& entry : HyperbolaLegend(s)) legend.push_back(std::move(entry));
  }
  return legend;
}

void DrawPlanFigure(const Canvas& canvas, const Plan& plan, const RenderOptions& options) {
  const Scenario& s = plan.scenario;
  const BeliefTree& tree = plan.tree;
  const Policy& policy = plan.policy;
  cairo_t* cr = canvas.cr();
  const std::vector<DrawnRoute> routes = MergedRoutes(plan);
  const std::vector<std::vector<int>> branches = MostProbableBranches(plan);

  // Data bounds: everything drawn, reach circles included.
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d hi = -lo;
  auto include = [&](const Eigen::Vector2d& p, double r) {
    lo = lo.cwiseMin(p - Eigen::Vector2d::Constant(r));
    hi = hi.cwiseMax(p + Eigen::Vector2d::Constant(r));
  };
  for (const Robot& robot : s.robots) include(robot.start, 0);
  for (const Destination& d : s.destinations) include(d.position, 0);
  for (int id : tree.decision_nodes()) {
    const BeliefNode& node = tree.node(id);
    for (int i = 0; i < s.num_robots(); ++i) {
      if (!Contains(node.alive, i)) continue;
      const Eigen::Vector2d at = PositionAt(s, tree, policy, id, i);
      include(at, options.show_reach_circles && tree.FinishDestination(id, i) < 0
                      ? ReachRadius(s, tree, id, i)
                      : 0.0);
      include(policy.waypoint(node.decision_index, i), 0);
    }
  }
  // Everything at one point (robots on their destinations): show a unit square around it.
  double span = (hi - lo).maxCoeff();
  if (!(span > 1e-9 * (1 + lo.cwiseAbs().maxCoeff()))) span = 1.0;
  lo -= Eigen::Vector2d::Constant(0.08 * span);
  hi += Eigen::Vector2d::Constant(0.08 * span);

  const bool hyperbola = options.show_hyperbola && s.num_destinations() == 2 && s.num_robots() > 0;
  const bool has_branches = std::any_of(branches.begin(), branches.end(),
                                        [](const std::vector<int>& b) { return !b.empty(); });
  const std::vector<LegendEntry> legend = PlanLegend(plan, options, hyperbola, has_branches);
  // The legend goes beside the map or under it, whichever leaves the map the larger scale
  // (wide missions like the thesis' gain a third from going under).
  const double w = options.width;
  const double h = options.height;
  const Eigen::Vector2d data = (hi - lo).cwiseMax(1e-9);
  const double side_width = std::clamp(0.3 * w, 200.0, 340.0);
  const Rect side_area{70, 70, w - 70 - side_width - 34, h - 70 - 52};
  const int columns = w >= 800 ? 3 : 2;
  const double under_width = w - 70 - 20;
  const double under_height = internal::LegendHeight(canvas, legend, under_width, columns);
  const Rect under_area{70, 70, w - 70 - 20, h - 70 - 52 - under_height - 6};
  auto scale = [&](const Rect& r) { return std::min(r.w / data.x(), r.h / data.y()); };
  const bool under = under_area.h > 120 && scale(under_area) > scale(side_area);
  const Rect area = under ? under_area : side_area;
  const double legend_width = under ? under_width : side_width;
  const int legend_columns = under ? columns : 1;
  const double legend_x = under ? area.x : area.right() + 18;
  const double legend_y = under ? h - under_height - 8 : area.y;
  const Axes axes = internal::EqualScaleAxes(area, lo, hi);
  const double unit = axes.XScale();  // pixels per unit length
  const std::vector<double> x_ticks = internal::NiceTicks(axes.x_min, axes.x_max, 8);
  const std::vector<double> y_ticks = internal::NiceTicks(axes.y_min, axes.y_max, 8);

  if (hyperbola) DrawHyperbola(canvas, axes, s);
  internal::DrawGrid(canvas, axes, x_ticks, y_ticks);

  cairo_save(cr);
  cairo_rectangle(cr, area.x, area.y, area.w, area.h);
  cairo_clip(cr);

  // Reach circles: where each robot can be at the next checkpoint, from every decision node.
  if (options.show_reach_circles) {
    for (int id : tree.decision_nodes()) {
      const BeliefNode& node = tree.node(id);
      for (int i = 0; i < s.num_robots(); ++i) {
        if (!Contains(node.alive, i) || tree.FinishDestination(id, i) >= 0) continue;
        const Eigen::Vector2d c = axes.ToScreen(PositionAt(s, tree, policy, id, i));
        cairo_new_sub_path(cr);
        cairo_arc(cr, c.x(), c.y(), ReachRadius(s, tree, id, i) * unit, 0, 2 * std::numbers::pi);
        // Faint for unlikely knowledge states: big trees stack dozens of circles.
        canvas.SetColor(internal::RobotColor(i).WithAlpha(0.06 * node.probability));
        cairo_fill_preserve(cr);
        cairo_set_line_width(cr, 1.0);
        canvas.SetColor(internal::RobotColor(i).WithAlpha(0.12 + 0.48 * node.probability));
        cairo_stroke(cr);
      }
    }
  }

  // Routes at the outcomes: dashed arrows, the arrow head short of the destination marker.
  constexpr double kMarkerHalf = 7.0;
  for (const DrawnRoute& route : routes) {
    const Color color = internal::RobotColor(route.robot);
    const Eigen::Vector2d a = axes.ToScreen(route.from);
    const Eigen::Vector2d b = axes.ToScreen(s.destinations[route.destination].position);
    const Eigen::Vector2d d = b - a;
    if (d.norm() < 1e-9) continue;
    const Eigen::Vector2d tip = b - d.normalized() * (kMarkerHalf + 3);
    const double dash[] = {6.0, 4.0};
    cairo_set_dash(cr, dash, 2, 0);
    cairo_set_line_width(cr, 1.5);
    cairo_set_line_cap(cr, CAIRO_LINE_CAP_BUTT);
    canvas.SetColor(color.WithAlpha(0.85));
    StrokeLine(canvas, a, tip - d.normalized() * 6);
    cairo_set_dash(cr, nullptr, 0, 0);
    internal::DrawArrowHead(canvas, tip, d, 11, color.WithAlpha(0.9));
  }

  // Waypoint segments: one stroke per decision node and alive robot, width and opacity growing
  // with the node's probability. The bevel join marks them (see render.h).
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_BEVEL);
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
  for (int id : tree.decision_nodes()) {
    const BeliefNode& node = tree.node(id);
    for (int i = 0; i < s.num_robots(); ++i) {
      if (!Contains(node.alive, i)) continue;
      const Eigen::Vector2d a = axes.ToScreen(PositionAt(s, tree, policy, id, i));
      const Eigen::Vector2d b = axes.ToScreen(policy.waypoint(node.decision_index, i));
      cairo_set_line_width(cr, 1.2 + 3.3 * node.probability);
      canvas.SetColor(internal::RobotColor(i).WithAlpha(0.35 + 0.65 * node.probability));
      StrokeLine(canvas, a, b);
      if (tree.FinishDestination(id, i) >= 0 && (b - a).norm() > 1e-9) {
        internal::DrawArrowHead(canvas, b - (b - a).normalized() * (kMarkerHalf + 3), b - a, 11,
                                internal::RobotColor(i));
      }
    }
  }
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_MITER);
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_BUTT);

  // Waypoints: a dot at every decision node's waypoint (not at finishes).
  for (int id : tree.decision_nodes()) {
    const BeliefNode& node = tree.node(id);
    for (int i = 0; i < s.num_robots(); ++i) {
      if (!Contains(node.alive, i) || tree.FinishDestination(id, i) >= 0) continue;
      FillCircle(canvas, axes.ToScreen(policy.waypoint(node.decision_index, i)),
                 2.5 + 2.0 * node.probability, internal::RobotColor(i), Color{1, 1, 1}, 1.0);
    }
  }

  LabelPlacer placer;
  // Robot starts and destinations, with their names.
  for (int i = 0; i < s.num_robots(); ++i) {
    const Eigen::Vector2d c = axes.ToScreen(s.robots[i].start);
    FillCircle(canvas, c, 7.5, internal::RobotColor(i), kInk, 1.5);
    placer.Block(Rect{c.x() - 8, c.y() - 8, 16, 16});
  }
  for (const Destination& d : s.destinations) {
    const Eigen::Vector2d c = axes.ToScreen(d.position);
    DrawDestinationMarker(canvas, c, kMarkerHalf);
    placer.Block(Rect{c.x() - 8, c.y() - 8, 16, 16});
  }
  for (int i = 0; i < s.num_robots(); ++i) {
    const Eigen::Vector2d c = axes.ToScreen(s.robots[i].start);
    const std::string& name = s.robots[i].name;
    const Rect size = canvas.MeasureText(name, 0, 0, kLabelFont, HAlign::kLeft, VAlign::kTop, true);
    const Rect box = placer.Place(AroundPoint(c, size.w + 2, size.h, 8), area);
    canvas.DrawText(name, box.x + 1, box.y, kLabelFont, internal::RobotColor(i).Mix(kInk, 0.35),
                    HAlign::kLeft, VAlign::kTop, true);
  }
  for (const Destination& d : s.destinations) {
    const Eigen::Vector2d c = axes.ToScreen(d.position);
    const std::string text = fmt::format("{}  M = {}", d.name, Trimmed(d.reward));
    const Rect size = canvas.MeasureText(text, 0, 0, kLabelFont, HAlign::kLeft, VAlign::kTop, true);
    std::vector<Rect> candidates = {{c.x() - size.w / 2, c.y() + 11, size.w, size.h},
                                    {c.x() - size.w / 2, c.y() - 11 - size.h, size.w, size.h}};
    for (const Rect& r : AroundPoint(c, size.w, size.h, 10)) candidates.push_back(r);
    const Rect box = placer.Place(candidates, area);
    canvas.DrawText(text, box.x, box.y, kLabelFont, kInk, HAlign::kLeft, VAlign::kTop, true);
  }

  // "P j" beside the waypoints of each robot's most probable branch (the thesis' P0, P1, ...).
  for (int i = 0; i < s.num_robots(); ++i) {
    for (int id : branches[i]) {
      const BeliefNode& node = tree.node(id);
      const Eigen::Vector2d c = axes.ToScreen(policy.waypoint(node.decision_index, i));
      const std::string text = fmt::format("P{}", node.checkpoint);
      const Rect size =
          canvas.MeasureText(text, 0, 0, kLabelFont, HAlign::kLeft, VAlign::kTop, true);
      const Rect box = placer.Place(AroundPoint(c, size.w, size.h, 4), area);
      canvas.DrawText(text, box.x, box.y, kLabelFont, internal::RobotColor(i).Mix(kInk, 0.35),
                      HAlign::kLeft, VAlign::kTop, true);
    }
  }

  // Completion probabilities, most likely first so they get the best places.
  struct Label {
    int robot;
    Eigen::Vector2d from, to;
    double probability;
  };
  std::vector<Label> labels;
  for (const DrawnRoute& route : routes) {
    labels.push_back({route.robot, axes.ToScreen(route.from),
                      axes.ToScreen(s.destinations[route.destination].position),
                      route.completion_probability});
  }
  for (const Outcome& finish : plan.evaluation.finishes) {
    for (const Route& route : finish.routes) {
      labels.push_back({route.robot,
                        axes.ToScreen(PositionAt(s, tree, policy, finish.node, route.robot)),
                        axes.ToScreen(s.destinations[route.destination].position),
                        route.completion_probability});
    }
  }
  std::stable_sort(labels.begin(), labels.end(),
                   [](const Label& a, const Label& b) { return a.probability > b.probability; });
  // Every line a label could be mistaken for: the routes and the waypoint segments.
  std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> lines;
  for (const Label& label : labels) lines.emplace_back(label.from, label.to);
  for (int id : tree.decision_nodes()) {
    for (int i = 0; i < s.num_robots(); ++i) {
      if (!Contains(tree.node(id).alive, i)) continue;
      lines.emplace_back(axes.ToScreen(PositionAt(s, tree, policy, id, i)),
                         axes.ToScreen(policy.waypoint(tree.node(id).decision_index, i)));
    }
  }
  for (std::size_t k = 0; k < labels.size(); ++k) {
    const Label& label = labels[k];
    const std::string text = Percent(label.probability);
    const Rect size = canvas.MeasureText(text, 0, 0, kLabelFont, HAlign::kLeft, VAlign::kTop, true);
    // A label must sit nearer its own route than any other line, or it reads as theirs.
    auto unambiguous = [&](const Rect& box) {
      if (lines.size() > 4000) return true;  // too many to check; placement stays quick
      const Eigen::Vector2d centre(box.x + box.w / 2, box.y + box.h / 2);
      const double own = DistanceToSegment(centre, label.from, label.to);
      for (std::size_t other = 0; other < lines.size(); ++other) {
        if (other == k) continue;
        if (DistanceToSegment(centre, lines[other].first, lines[other].second) < own + 2) {
          return false;
        }
      }
      return true;
    };
    if (static_cast<int>(k) >= options.max_route_labels) break;
    // The few most probable labels are always written; past them, crowded ones are left out.
    constexpr std::size_t kAlwaysLabelled = 8;
    const std::vector<Rect> candidates = AlongSegment(label.from, label.to, size.w + 8, size.h + 3);
    std::optional<Rect> placed = k < kAlwaysLabelled
                                     ? placer.Place(candidates, area, unambiguous)
                                     : placer.TryPlace(candidates, area, unambiguous);
    if (!placed) continue;
    const Rect box = *placed;
    const Color color = internal::RobotColor(label.robot);
    canvas.DrawLabel(text, box, kLabelFont, color.Mix(kInk, 0.45), color.WithAlpha(0.8));
  }
  cairo_restore(cr);
  internal::DrawFrame(canvas, axes, x_ticks, y_ticks, "x", "y");

  // Title and legend.
  DrawTitle(canvas,
            options.title.empty()
                ? fmt::format("{}: expected reward {:.4f}", s.name.empty() ? "plan" : s.name,
                              plan.evaluation.expected_reward)
                : options.title,
            PlanSubtitle(s));
  internal::DrawLegend(canvas, legend, legend_x, legend_y, legend_width, legend_columns);
}

// ----- Convergence ---------------------------------------------------------------------------

void CheckSeries(const std::vector<ConvergenceSeries>& series) {
  if (series.empty()) throw std::invalid_argument("RenderConvergence: no series to draw");
  for (const ConvergenceSeries& one : series) {
    if (one.points.empty()) {
      throw std::invalid_argument(
          fmt::format("RenderConvergence: series '{}' has no points", one.label));
    }
    std::int64_t previous = 0;
    for (const auto& [trials, average] : one.points) {
      if (trials <= previous || !std::isfinite(average)) {
        throw std::invalid_argument(fmt::format(
            "RenderConvergence: series '{}': point ({}, {}) must have trials > {} and a finite "
            "average",
            one.label, trials, average, previous));
      }
      previous = trials;
    }
    if (one.exact && !std::isfinite(*one.exact)) {
      throw std::invalid_argument(fmt::format(
          "RenderConvergence: series '{}': exact = {} is not finite", one.label, *one.exact));
    }
  }
}

void DrawConvergenceFigure(const Canvas& canvas, const std::vector<ConvergenceSeries>& series,
                           const RenderOptions& options) {
  cairo_t* cr = canvas.cr();
  std::int64_t max_trials = 1;
  double y_lo = std::numeric_limits<double>::infinity();
  double y_hi = -y_lo;
  for (const ConvergenceSeries& one : series) {
    max_trials = std::max(max_trials, one.points.back().first);
  }
  // The first trials swing wildly; fitting the axis to them would flatten everything after.
  const std::int64_t fit_from = std::max<std::int64_t>(10, max_trials / 1000);
  for (const ConvergenceSeries& one : series) {
    for (const auto& [trials, average] : one.points) {
      if (trials >= fit_from || one.points.back().first < fit_from) {
        y_lo = std::min(y_lo, average);
        y_hi = std::max(y_hi, average);
      }
    }
    if (one.exact) {
      y_lo = std::min(y_lo, *one.exact);
      y_hi = std::max(y_hi, *one.exact);
    }
  }
  internal::NiceRange(&y_lo, &y_hi);
  const Rect area{80, 70, options.width - 80 - 30.0, options.height - 70 - 62.0};
  Axes axes;
  axes.area = area;
  axes.log_x = true;
  axes.x_min = 1;
  axes.x_max = std::max<double>(10, max_trials);
  axes.y_min = y_lo;
  axes.y_max = y_hi;
  const std::vector<double> x_ticks = internal::DecadeTicks(axes.x_min, axes.x_max);
  const std::vector<double> y_ticks = internal::NiceTicks(y_lo, y_hi, 8);
  internal::DrawGrid(canvas, axes, x_ticks, y_ticks);

  cairo_save(cr);
  cairo_rectangle(cr, area.x, area.y, area.w, area.h);
  cairo_clip(cr);
  std::vector<LegendEntry> legend;
  for (std::size_t k = 0; k < series.size(); ++k) {
    const ConvergenceSeries& one = series[k];
    const Color color = internal::RobotColor(static_cast<int>(k) + 2);
    if (one.exact) {
      const double dash[] = {8.0, 4.0};
      cairo_set_dash(cr, dash, 2, 0);
      cairo_set_line_width(cr, 1.6);
      canvas.SetColor(color.Mix(kInk, 0.3));
      StrokeLine(canvas, {area.x, axes.Y(*one.exact)}, {area.right(), axes.Y(*one.exact)});
      cairo_set_dash(cr, nullptr, 0, 0);
    }
    // One vertex per half pixel is all a reader can see; millions of trials stay small files.
    cairo_set_line_width(cr, 1.4);
    cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
    canvas.SetColor(color);
    double last_x = -1e300;
    for (std::size_t p = 0; p < one.points.size(); ++p) {
      const auto& [trials, average] = one.points[p];
      const double x = axes.X(static_cast<double>(trials));
      if (p + 1 < one.points.size() && x - last_x < 0.5) continue;
      if (last_x == -1e300) {
        cairo_move_to(cr, x, axes.Y(average));
      } else {
        cairo_line_to(cr, x, axes.Y(average));
      }
      last_x = x;
    }
    cairo_stroke(cr);
    cairo_set_line_join(cr, CAIRO_LINE_JOIN_MITER);
    legend.push_back({[color](const Canvas& c, double x, double y) {
                        cairo_set_line_width(c.cr(), 1.8);
                        c.SetColor(color);
                        StrokeLine(c, {x, y + 7}, {x + 28, y + 7});
                      },
                      fmt::format("{}: running average, {} trials: {:.4f}", one.label,
                                  one.points.back().first, one.points.back().second)});
    if (one.exact) {
      legend.push_back({[color](const Canvas& c, double x, double y) {
                          const double dash[] = {8.0, 4.0};
                          cairo_set_dash(c.cr(), dash, 2, 0);
                          cairo_set_line_width(c.cr(), 1.6);
                          c.SetColor(color.Mix(kInk, 0.3));
                          StrokeLine(c, {x, y + 7}, {x + 28, y + 7});
                        },
                        fmt::format("{}: exact expected reward {:.4f}", one.label, *one.exact)});
    }
  }
  cairo_restore(cr);
  internal::DrawFrame(canvas, axes, x_ticks, y_ticks, "number of trials (log scale)",
                      "running average reward");
  DrawTitle(canvas, options.title.empty() ? "Monte Carlo convergence" : options.title,
            "running average of simulated rewards; dashed: exact expected reward");
  const double legend_width = std::min(area.w * 0.6, 460.0);
  internal::DrawLegend(canvas, legend, area.right() - legend_width - 10, area.y + 10, legend_width);
}

// ----- Sweep ---------------------------------------------------------------------------------

std::string SweepAxisLabel(const SweepResult& sweep) {
  const Scenario& s = sweep.scenario;
  switch (sweep.spec.parameter) {
    case SweepParameter::kSurvival:
      return fmt::format("{}'s probability of being alive at τ = {}", s.robots[sweep.target].name,
                         Trimmed(s.checkpoints.back()));
    case SweepParameter::kFailureRate:
      return fmt::format("{}'s failure rate", s.robots[sweep.target].name);
    case SweepParameter::kReward:
      return fmt::format("reward of {}", s.destinations[sweep.target].name);
  }
  return "parameter";
}

bool HasFirstWaypoint(const SweepResult& sweep) {
  return std::any_of(sweep.points.begin(), sweep.points.end(),
                     [](const SweepPoint& p) { return p.first_waypoint.allFinite(); });
}

// The swept quantity in the thesis' notation: p, lambda or M(d).
std::string SweepSymbol(const SweepResult& sweep) {
  switch (sweep.spec.parameter) {
    case SweepParameter::kSurvival:
      return "p";
    case SweepParameter::kFailureRate:
      return "λ";
    case SweepParameter::kReward:
      return fmt::format("M({})", sweep.scenario.destinations[sweep.target].name);
  }
  return "value";
}

// Angle of each waypoint around the watched robot's start, in degrees, unwrapped so that a
// smooth move stays smooth across +-180.
std::vector<double> WaypointAngles(const SweepResult& sweep) {
  const Eigen::Vector2d start = sweep.scenario.robots[sweep.watched].start;
  std::vector<double> angles;
  double previous = std::numeric_limits<double>::quiet_NaN();
  for (const SweepPoint& point : sweep.points) {
    const Eigen::Vector2d d = point.first_waypoint - start;
    if (!d.allFinite() || d.norm() < 1e-12) {
      angles.push_back(std::numeric_limits<double>::quiet_NaN());
      continue;
    }
    double angle = std::atan2(d.y(), d.x()) * 180 / std::numbers::pi;
    if (std::isfinite(previous)) angle += 360 * std::round((previous - angle) / 360);
    angles.push_back(angle);
    previous = angle;
  }
  return angles;
}

void DrawSweepFigure(const Canvas& canvas, const SweepResult& sweep, const RenderOptions& options) {
  cairo_t* cr = canvas.cr();
  const Scenario& s = sweep.scenario;
  const int watched = sweep.watched;
  const std::string& watched_name = s.robots[watched].name;
  const double p_lo = sweep.points.front().parameter;
  const double p_hi = sweep.points.back().parameter;
  auto shade = [&](double p) {
    return internal::Colormap(p_hi > p_lo ? (p - p_lo) / (p_hi - p_lo) : 0.5);
  };
  const std::string x_label = SweepAxisLabel(sweep);

  // Left: the map.
  const double map_width = std::floor(options.width * 0.5);
  const Rect map_area{68, 70, map_width - 68 - 16, options.height - 70 - 110.0};
  const double radius =
      s.num_checkpoints() > 0 ? s.robots[watched].speed * s.checkpoints.front() : 0.0;
  // Zoomed on the reach circle, where the point moves (Figure 13); destinations outside the
  // view are shown by arrows at the edge pointing at them.
  Eigen::Vector2d lo = s.robots[watched].start - Eigen::Vector2d::Constant(radius);
  Eigen::Vector2d hi = s.robots[watched].start + Eigen::Vector2d::Constant(radius);
  for (const SweepPoint& point : sweep.points) {
    if (!point.first_waypoint.allFinite()) continue;
    lo = lo.cwiseMin(point.first_waypoint);
    hi = hi.cwiseMax(point.first_waypoint);
  }
  if (!(radius > 0)) {
    for (const Destination& d : s.destinations) {
      lo = lo.cwiseMin(d.position);
      hi = hi.cwiseMax(d.position);
    }
  }
  const double span = std::max((hi - lo).maxCoeff(), 1e-6);
  lo -= Eigen::Vector2d::Constant(0.3 * span);
  hi += Eigen::Vector2d::Constant(0.3 * span);
  const Axes map = internal::EqualScaleAxes(map_area, lo, hi);
  const std::vector<double> mx_ticks = internal::NiceTicks(map.x_min, map.x_max, 6);
  const std::vector<double> my_ticks = internal::NiceTicks(map.y_min, map.y_max, 6);
  // A reward sweep moves the hyperbola itself: no single shading is right then.
  const bool hyperbola = options.show_hyperbola && s.num_destinations() == 2 &&
                         sweep.spec.parameter != SweepParameter::kReward;
  if (hyperbola) DrawHyperbola(canvas, map, s);
  internal::DrawGrid(canvas, map, mx_ticks, my_ticks);
  cairo_save(cr);
  cairo_rectangle(cr, map_area.x, map_area.y, map_area.w, map_area.h);
  cairo_clip(cr);
  const Eigen::Vector2d start = map.ToScreen(s.robots[watched].start);
  if (options.show_reach_circles && radius > 0) {
    cairo_new_sub_path(cr);
    cairo_arc(cr, start.x(), start.y(), radius * map.XScale(), 0, 2 * std::numbers::pi);
    cairo_set_line_width(cr, 1.2);
    canvas.SetColor(internal::RobotColor(watched).WithAlpha(0.7));
    cairo_stroke(cr);
  }
  LabelPlacer placer;
  for (const Destination& d : s.destinations) {
    const Eigen::Vector2d c = map.ToScreen(d.position);
    DrawDestinationMarker(canvas, c, 6);
    placer.Block(Rect{c.x() - 7, c.y() - 7, 14, 14});
  }
  if (sweep.spec.parameter != SweepParameter::kReward) {
    const Eigen::Vector2d c = map.ToScreen(s.robots[sweep.target].start);
    FillCircle(canvas, c, 6, internal::RobotColor(sweep.target), kInk, 1.2);
    placer.Block(Rect{c.x() - 7, c.y() - 7, 14, 14});
  }
  FillCircle(canvas, start, 6.5, internal::RobotColor(watched), kInk, 1.2);
  placer.Block(Rect{start.x() - 7, start.y() - 7, 14, 14});
  if (sweep.jump) {
    const Eigen::Vector2d a = map.ToScreen(sweep.jump->before);
    const Eigen::Vector2d b = map.ToScreen(sweep.jump->after);
    if ((b - a).norm() > 14) {
      const Color red = internal::HexColor("#d62728");
      const double dash[] = {5.0, 3.0};
      cairo_set_dash(cr, dash, 2, 0);
      cairo_set_line_width(cr, 1.6);
      canvas.SetColor(red);
      StrokeLine(canvas, a, b - (b - a).normalized() * 9);
      cairo_set_dash(cr, nullptr, 0, 0);
      internal::DrawArrowHead(canvas, b - (b - a).normalized() * 2, b - a, 10, red);
    }
  }
  for (const SweepPoint& point : sweep.points) {
    if (!point.first_waypoint.allFinite()) continue;
    FillCircle(canvas, map.ToScreen(point.first_waypoint), 4.2, shade(point.parameter),
               kInk.WithAlpha(0.6), 0.6);
  }
  // Inside the view, inset by `margin` pixels.
  auto in_view = [&](const Eigen::Vector2d& screen, double margin) {
    return screen.x() >= map_area.x + margin && screen.x() <= map_area.right() - margin &&
           screen.y() >= map_area.y + margin && screen.y() <= map_area.bottom() - margin;
  };
  for (int j = 0; j < s.num_destinations(); ++j) {
    const Destination& d = s.destinations[j];
    Eigen::Vector2d c = map.ToScreen(d.position);
    if (!in_view(c, 0)) {
      // Where the line from the start towards d leaves the view (inset), an arrow towards d.
      const Eigen::Vector2d dir = c - start;
      double t = 1.0;
      constexpr double kInset = 14;
      if (dir.x() != 0) {
        t = std::min(t,
                     ((dir.x() > 0 ? map_area.right() - kInset : map_area.x + kInset) - start.x()) /
                         dir.x());
      }
      if (dir.y() != 0) {
        t = std::min(
            t, ((dir.y() > 0 ? map_area.bottom() - kInset : map_area.y + kInset) - start.y()) /
                   dir.y());
      }
      c = start + std::max(t, 0.0) * dir;
      internal::DrawArrowHead(canvas, c, dir, 14, kInk);
      placer.Block(Rect{c.x() - 8, c.y() - 8, 16, 16});
    }
    const bool swept = sweep.spec.parameter == SweepParameter::kReward && j == sweep.target;
    const std::string text =
        swept ? fmt::format("{}  M = {} … {}", d.name, Trimmed(p_lo), Trimmed(p_hi))
              : fmt::format("{}  M = {}", d.name, Trimmed(d.reward));
    const Rect size = canvas.MeasureText(text, 0, 0, kLabelFont, HAlign::kLeft, VAlign::kTop, true);
    std::vector<Rect> candidates = {{c.x() - size.w / 2, c.y() + 10, size.w, size.h}};
    for (const Rect& r : AroundPoint(c, size.w, size.h, 9)) candidates.push_back(r);
    const Rect box = placer.Place(candidates, map_area);
    canvas.DrawText(text, box.x, box.y, kLabelFont, kInk, HAlign::kLeft, VAlign::kTop, true);
  }
  std::vector<int> named = {watched};
  if (sweep.spec.parameter != SweepParameter::kReward) named.push_back(sweep.target);
  for (int i : named) {
    const Eigen::Vector2d c = map.ToScreen(s.robots[i].start);
    if (!in_view(c, 0)) continue;
    const Rect size =
        canvas.MeasureText(s.robots[i].name, 0, 0, kLabelFont, HAlign::kLeft, VAlign::kTop, true);
    const Rect box = placer.Place(AroundPoint(c, size.w, size.h, 8), map_area);
    canvas.DrawText(s.robots[i].name, box.x, box.y, kLabelFont,
                    internal::RobotColor(i).Mix(kInk, 0.35), HAlign::kLeft, VAlign::kTop, true);
  }
  cairo_restore(cr);
  internal::DrawFrame(canvas, map, mx_ticks, my_ticks, "x", "y");

  // The colour bar under the map: which colour is which swept value.
  {
    const Rect bar{map_area.x + 40, map_area.bottom() + 50, map_area.w - 80, 12};
    cairo_pattern_t* gradient = cairo_pattern_create_linear(bar.x, 0, bar.right(), 0);
    for (int k = 0; k <= 8; ++k) {
      const Color c = internal::Colormap(k / 8.0);
      cairo_pattern_add_color_stop_rgb(gradient, k / 8.0, c.r, c.g, c.b);
    }
    cairo_rectangle(cr, bar.x, bar.y, bar.w, bar.h);
    cairo_set_source(cr, gradient);
    cairo_fill(cr);
    cairo_pattern_destroy(gradient);
    canvas.DrawText(Trimmed(p_lo), bar.x - 6, bar.y + bar.h / 2, kTickFont, kInk, HAlign::kRight,
                    VAlign::kMiddle);
    canvas.DrawText(Trimmed(p_hi), bar.right() + 6, bar.y + bar.h / 2, kTickFont, kInk,
                    HAlign::kLeft, VAlign::kMiddle);
    canvas.DrawText(fmt::format("{}'s first waypoint, coloured by the swept value", watched_name),
                    bar.x + bar.w / 2, bar.bottom() + 5, kTickFont, kInk, HAlign::kCenter,
                    VAlign::kTop);
  }

  // Right: expected reward (top) and the waypoint's angle (bottom) against the value.
  const double right_x = map_width + 64;
  const double right_w = options.width - right_x - 24;
  const double panel_h = (options.height - 70 - 60 - 58) / 2.0;
  const Rect top{right_x, 70, right_w, panel_h};
  const Rect bottom{right_x, 70 + panel_h + 58, right_w, panel_h};
  const double jump_at = sweep.jump ? 0.5 * (sweep.jump->low + sweep.jump->high)
                                    : std::numeric_limits<double>::quiet_NaN();

  auto draw_panel = [&](const Rect& area, const std::vector<double>& values,
                        std::string_view y_label, bool break_at_jump, bool colour_points) {
    double y_lo = std::numeric_limits<double>::infinity();
    double y_hi = -y_lo;
    for (double v : values) {
      if (std::isfinite(v)) {
        y_lo = std::min(y_lo, v);
        y_hi = std::max(y_hi, v);
      }
    }
    if (!std::isfinite(y_lo)) {
      y_lo = 0;
      y_hi = 1;
    }
    internal::NiceRange(&y_lo, &y_hi);
    Axes axes;
    axes.area = area;
    axes.x_min = p_lo;
    axes.x_max = p_hi;
    axes.y_min = y_lo;
    axes.y_max = y_hi;
    const std::vector<double> x_ticks = internal::NiceTicks(p_lo, p_hi, 5);
    const std::vector<double> y_ticks = internal::NiceTicks(y_lo, y_hi, 5);
    internal::DrawGrid(canvas, axes, x_ticks, y_ticks);
    cairo_save(cr);
    cairo_rectangle(cr, area.x, area.y, area.w, area.h);
    cairo_clip(cr);
    if (std::isfinite(jump_at)) {
      const double dash[] = {3.0, 3.0};
      cairo_set_dash(cr, dash, 2, 0);
      cairo_set_line_width(cr, 1.2);
      canvas.SetColor(internal::HexColor("#d62728", 0.8));
      StrokeLine(canvas, {axes.X(jump_at), area.y}, {axes.X(jump_at), area.bottom()});
      cairo_set_dash(cr, nullptr, 0, 0);
    }
    cairo_set_line_width(cr, 1.6);
    cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
    canvas.SetColor(kInk.WithAlpha(0.8));
    bool pen_down = false;
    for (std::size_t k = 0; k < values.size(); ++k) {
      if (!std::isfinite(values[k])) {
        pen_down = false;
        continue;
      }
      const double x = axes.X(sweep.points[k].parameter);
      const double y = axes.Y(values[k]);
      // The jump lies between the two neighbouring values that bracket it: lift the pen there.
      const bool across_jump = break_at_jump && sweep.jump && k > 0 &&
                               sweep.points[k - 1].parameter <= sweep.jump->low &&
                               sweep.points[k].parameter >= sweep.jump->high;
      if (!pen_down || across_jump) {
        cairo_move_to(cr, x, y);
      } else {
        cairo_line_to(cr, x, y);
      }
      pen_down = true;
    }
    cairo_stroke(cr);
    for (std::size_t k = 0; k < values.size(); ++k) {
      if (!std::isfinite(values[k])) continue;
      const Eigen::Vector2d c(axes.X(sweep.points[k].parameter), axes.Y(values[k]));
      FillCircle(canvas, c, 3.2, colour_points ? shade(sweep.points[k].parameter) : kInk,
                 kInk.WithAlpha(0.6), colour_points ? 0.6 : 0.0);
    }
    cairo_restore(cr);
    internal::DrawFrame(canvas, axes, x_ticks, y_ticks, x_label, y_label);
    return axes;
  };
  std::vector<double> rewards;
  for (const SweepPoint& point : sweep.points) rewards.push_back(point.expected_reward);
  draw_panel(top, rewards, "expected reward", false, false);
  const Axes angle_axes =
      draw_panel(bottom, WaypointAngles(sweep),
                 fmt::format("{}'s first waypoint: angle (°)", watched_name), true, true);
  if (sweep.jump) {
    const std::string text = fmt::format("jump at {} ≈ {:.3f}", SweepSymbol(sweep), jump_at);
    // In a corner beside the jump line that no point of the curve covers.
    const std::vector<double> angles = WaypointAngles(sweep);
    LabelPlacer corners;
    for (std::size_t k = 0; k < angles.size(); ++k) {
      if (!std::isfinite(angles[k])) continue;
      corners.Block(
          {angle_axes.X(sweep.points[k].parameter) - 5, angle_axes.Y(angles[k]) - 5, 10, 10});
    }
    const Rect size = canvas.MeasureText(text, 0, 0, kLabelFont, HAlign::kLeft, VAlign::kTop, true);
    const double w = size.w + 8;
    const double h = size.h + 4;
    const double x = angle_axes.X(jump_at);
    const Rect box = corners.Place({{x + 6, bottom.y + 6, w, h},
                                    {x - 6 - w, bottom.y + 6, w, h},
                                    {x + 6, bottom.bottom() - 6 - h, w, h},
                                    {x - 6 - w, bottom.bottom() - 6 - h, w, h},
                                    {x + 6, bottom.y + (bottom.h - h) / 2, w, h},
                                    {x - 6 - w, bottom.y + (bottom.h - h) / 2, w, h}},
                                   bottom);
    canvas.DrawLabel(text, box, kLabelFont, internal::HexColor("#b01c1c"),
                     internal::HexColor("#d62728", 0.8));
  }

  DrawTitle(canvas,
            options.title.empty()
                ? fmt::format("{}: sweeping {}", s.name.empty() ? "sweep" : s.name, x_label)
                : options.title,
            fmt::format("{} values; {}'s first waypoint {}", sweep.points.size(), watched_name,
                        sweep.jump                ? fmt::format("jumps at {:.4f}", jump_at)
                        : HasFirstWaypoint(sweep) ? "moves without a jump"
                                                  : "does not exist (no decision at time 0)"));
}

template <typename Draw>
std::string Render(ImageFormat format, const RenderOptions& options, const Draw& draw) {
  ThrowUnlessValid(options);
  Canvas canvas(format, options.width, options.height);
  draw(canvas);
  return canvas.Finish();
}

}  // namespace

namespace internal {

PreferenceRegion SecondDestinationRegion(const Scenario& scenario, double speed,
                                         const Eigen::Vector2d& centre, double radius) {
  if (scenario.num_destinations() != 2 || !(speed > 0)) {
    throw std::invalid_argument(
        fmt::format("SecondDestinationRegion: need 2 destinations and speed > 0 (got {} and {})",
                    scenario.num_destinations(), speed));
  }
  const Eigen::Vector2d d1 = scenario.destinations[0].position;
  const Eigen::Vector2d d2 = scenario.destinations[1].position;
  PreferenceRegion region;
  region.offset = speed * (scenario.destinations[1].reward - scenario.destinations[0].reward) /
                  scenario.time_cost;
  const double a = region.offset;
  const double distance = (d2 - d1).norm();
  // |d2 - q| - |d1 - q| always lies in [-distance, distance].
  if (distance == 0.0 ? a > 0 : a >= distance) {
    region.kind = PreferenceRegion::Kind::kSecondEverywhere;
    return region;
  }
  if (distance == 0.0 ? a <= 0 : a <= -distance) {
    region.kind = PreferenceRegion::Kind::kFirstEverywhere;
    return region;
  }
  // Local frame: origin at the midpoint, x along d1 -> d2 (foci at -+distance/2). The level set
  // |d2 - q| - |d1 - q| = a is the branch x = -(a/2) cosh(s), y = B sinh(s) with
  // B^2 = (distance/2)^2 - (a/2)^2: on d1's side for a > 0, d2's for a < 0. d2 wins to its right.
  const Eigen::Vector2d mid = (d1 + d2) / 2;
  const Eigen::Vector2d u = (d2 - d1) / distance;
  const Eigen::Vector2d w(-u.y(), u.x());
  const double half_width = (centre - mid).norm() + radius + distance;
  const double b = std::sqrt(distance * distance / 4 - a * a / 4);
  const double s_max = std::asinh(half_width / b);
  constexpr int kSamples = 720;
  double far_x = half_width;
  for (int i = 0; i <= kSamples; ++i) {
    const double s = -s_max + 2 * s_max * i / kSamples;
    const double x = -(a / 2) * std::cosh(s);
    far_x = std::max(far_x, std::abs(x) + half_width);
    region.boundary.push_back(mid + x * u + b * std::sinh(s) * w);
  }
  region.far_side = {mid + far_x * u + half_width * w, mid + far_x * u - half_width * w};
  return region;
}

}  // namespace internal

std::string_view ToString(ImageFormat format) {
  switch (format) {
    case ImageFormat::kSvg:
      return "svg";
    case ImageFormat::kPng:
      return "png";
    case ImageFormat::kPdf:
      return "pdf";
  }
  return "unknown";
}

ImageFormat ParseImageFormat(std::string_view text) {
  for (ImageFormat format : {ImageFormat::kSvg, ImageFormat::kPng, ImageFormat::kPdf}) {
    if (text == ToString(format)) return format;
  }
  throw std::invalid_argument(
      fmt::format("unknown image format '{}' (want svg, png or pdf)", text));
}

ImageFormat ImageFormatFromPath(const std::string& path) {
  std::string extension = std::filesystem::path(path).extension().string();
  if (extension.empty()) {
    throw std::invalid_argument(
        fmt::format("'{}' has no extension: name the image .svg, .png or .pdf", path));
  }
  std::string lower = extension.substr(1);
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  for (ImageFormat format : {ImageFormat::kSvg, ImageFormat::kPng, ImageFormat::kPdf}) {
    if (lower == ToString(format)) return format;
  }
  throw std::invalid_argument(fmt::format(
      "unknown image extension '{}' in '{}' (want .svg, .png or .pdf)", extension, path));
}

bool RenderOptions::IsValid(std::string* why) const {
  auto fail = [&](std::string message) {
    if (why != nullptr) *why = std::move(message);
    return false;
  };
  if (width < 480 || width > 20000) {
    return fail(fmt::format("width = {} must be in [480, 20000] pixels", width));
  }
  if (height < 360 || height > 20000) {
    return fail(fmt::format("height = {} must be in [360, 20000] pixels", height));
  }
  if (max_route_labels < 0) {
    return fail(fmt::format("max_route_labels = {} must be >= 0", max_route_labels));
  }
  return true;
}

std::string RenderPlanToString(const Plan& plan, const RenderOptions& options, ImageFormat format) {
  return Render(format, options,
                [&](const Canvas& canvas) { DrawPlanFigure(canvas, plan, options); });
}

void RenderPlan(const Plan& plan, const RenderOptions& options, const std::string& path) {
  const ImageFormat format = ImageFormatFromPath(path);
  WriteFileAtomically(path, RenderPlanToString(plan, options, format));
}

std::string RenderConvergenceToString(const std::vector<ConvergenceSeries>& series,
                                      const RenderOptions& options, ImageFormat format) {
  CheckSeries(series);
  return Render(format, options,
                [&](const Canvas& canvas) { DrawConvergenceFigure(canvas, series, options); });
}

void RenderConvergence(const std::vector<ConvergenceSeries>& series, const RenderOptions& options,
                       const std::string& path) {
  const ImageFormat format = ImageFormatFromPath(path);
  WriteFileAtomically(path, RenderConvergenceToString(series, options, format));
}

std::string RenderSweepToString(const SweepResult& sweep, const RenderOptions& options,
                                ImageFormat format) {
  if (sweep.points.size() < 2 || sweep.watched < 0 ||
      sweep.watched >= sweep.scenario.num_robots() || sweep.target < 0) {
    throw std::invalid_argument(fmt::format(
        "RenderSweep: need at least 2 points and a watched robot (got {} points, watched {})",
        sweep.points.size(), sweep.watched));
  }
  return Render(format, options,
                [&](const Canvas& canvas) { DrawSweepFigure(canvas, sweep, options); });
}

void RenderSweep(const SweepResult& sweep, const RenderOptions& options, const std::string& path) {
  const ImageFormat format = ImageFormatFromPath(path);
  WriteFileAtomically(path, RenderSweepToString(sweep, options, format));
}

}  // namespace hedge

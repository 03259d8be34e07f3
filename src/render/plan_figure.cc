// The plan figure (thesis Figures 5, 7, 9, 14): the map of starts, destinations, reach
// circles, waypoint segments and routes, with their labels and a legend.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>
#include <optional>

#include "render/figures.h"
#include "render/layout.h"
#include "render/preference_shading.h"

namespace hedge::internal {
namespace {

// "0.05", or a schedule as "0.01 to t = 20, then 0.05".
std::string RateLabel(const FailureRate& rate) {
  std::string label;
  for (std::size_t p = 0; p < rate.pieces.size(); ++p) {
    if (p > 0) label += ", then ";
    label += Trimmed(rate.pieces[p].rate);
    if (p + 1 < rate.pieces.size()) label += " to t = " + Trimmed(rate.pieces[p].until);
  }
  return label;
}

// A route drawn once: routes that share robot, start and destination are one arrow.
struct DrawnRoute {
  int robot = -1;
  int destination = -1;
  // The outcome the route is drawn for (the first of those merged).
  int node = -1;
  Eigen::Vector2d from = Eigen::Vector2d::Zero();
  double completion_probability = 0.0;
};

// Whether the routes are drawn one arrow per robot and destination (RenderOptions::route_arrows),
// given how many arrows drawing each would take.
bool AggregateRoutes(const RenderOptions& options, std::size_t each_arrows) {
  switch (options.route_arrows) {
    case RenderOptions::RouteArrows::kEach:
      return false;
    case RenderOptions::RouteArrows::kPerDestination:
      return true;
    case RenderOptions::RouteArrows::kAuto:
      break;
  }
  return each_arrows > static_cast<std::size_t>(RenderOptions::kMaxEachRouteArrows);
}

// The routes to draw; *aggregated (unless null) says whether they are one per robot and
// destination.
std::vector<DrawnRoute> MergedRoutes(const Plan& plan, const RenderOptions& options,
                                     bool* aggregated = nullptr) {
  const double min_probability = options.min_probability;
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
        routes.push_back(
            {route.robot, route.destination, outcome.node, from, route.completion_probability});
      }
    }
  }
  // Counted before the probability floor: many routes that are each below it still add up to
  // chances worth an arrow per destination.
  const bool per_destination = AggregateRoutes(options, routes.size());
  if (aggregated != nullptr) *aggregated = per_destination;
  if (!per_destination) {
    std::erase_if(routes,
                  [&](const DrawnRoute& r) { return r.completion_probability < min_probability; });
    return routes;
  }
  // One arrow per robot and destination: the sum, drawn from its most probable route's start.
  std::vector<DrawnRoute> summed;
  std::vector<double> largest;
  for (const DrawnRoute& route : routes) {
    auto same = std::find_if(summed.begin(), summed.end(), [&](const DrawnRoute& r) {
      return r.robot == route.robot && r.destination == route.destination;
    });
    if (same == summed.end()) {
      summed.push_back(route);
      largest.push_back(route.completion_probability);
      continue;
    }
    const std::size_t at = static_cast<std::size_t>(same - summed.begin());
    same->completion_probability += route.completion_probability;
    if (route.completion_probability > largest[at]) {
      largest[at] = route.completion_probability;
      same->node = route.node;
      same->from = route.from;
    }
  }
  const double threshold = std::max(min_probability, options.min_route_probability);
  std::erase_if(summed, [&](const DrawnRoute& r) { return r.completion_probability < threshold; });
  return summed;
}

// The decision nodes where every robot of the root is still alive and deciding: the path the
// plan is about, drawn solid whatever its probability (with many checkpoints that probability
// falls toward 0 and the path faded under the routes).
std::vector<bool> AllAliveChain(const BeliefTree& tree) {
  std::vector<bool> on(tree.num_nodes(), false);
  if (tree.num_nodes() == 0 || tree.node(0).kind != NodeKind::kDecision) return on;
  const RobotSet all = tree.node(0).alive;
  for (int id = 0; id >= 0;) {
    on[id] = true;
    const BeliefNode& node = tree.node(id);
    int next = -1;
    for (int c = node.first_child; c < node.first_child + node.num_children; ++c) {
      if (tree.node(c).kind == NodeKind::kDecision && tree.node(c).alive == all) next = c;
    }
    id = next;
  }
  return on;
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

std::string PlanSubtitle(const Scenario& s) {
  // A long list is abbreviated to its first three and its last.
  constexpr int kListed = 6;
  std::vector<std::string> checkpoints;
  for (int j = 0; j < s.num_checkpoints(); ++j) {
    if (s.num_checkpoints() > kListed && j == 3) {
      checkpoints.push_back(fmt::format("… ({} in all)", s.num_checkpoints()));
      j = s.num_checkpoints() - 2;
      continue;
    }
    checkpoints.push_back(Trimmed(s.checkpoints[j]));
  }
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

// Legend samples are drawn in a box sample_width x sample_height with its top-left at (x, y).
void RouteSample(const Canvas& c, const Style& style, double x, double y, bool dashed) {
  const double mid = y + style.sample_height / 2;
  if (dashed) {
    const double dash[] = {6.0, 4.0};
    cairo_set_dash(c.cr(), dash, 2, 0);
  }
  cairo_set_line_width(c.cr(), dashed ? 1.5 : 2.5);
  c.SetColor(style.ink);
  StrokeLine(c, {x, mid}, {x + 20, mid});
  cairo_set_dash(c.cr(), nullptr, 0, 0);
  DrawArrowHead(c, {x + style.sample_width, mid}, {1, 0}, 9, style.ink);
}

// What the legend must explain beyond the plan and options.
struct LegendNeeds {
  bool shading = false;
  bool has_branches = false;
  bool aggregated = false;  // routes drawn one per robot and destination
  bool per_robot = false;   // one map per robot, each titled with its robot
};

// `compact`: short labels, for figures too small for the full ones.
std::vector<LegendEntry> PlanLegend(const Plan& plan, const RenderOptions& options,
                                    const Style& style, const LegendNeeds& needs, bool compact) {
  const bool shading = needs.shading;
  const bool has_branches = needs.has_branches;
  auto pick = [compact](const char* full, const char* brief) { return compact ? brief : full; };
  const Scenario& s = plan.scenario;
  const bool decides = plan.tree.num_decision_nodes() > 0;
  const Color ink = style.ink;
  std::vector<LegendEntry> legend;
  // Compact legends leave the robots to their names on the map (in their colours): with 6
  // robots their entries alone took a quarter of a column figure.
  // Per-robot maps name their robot in their titles.
  for (int i = 0; i < (compact || needs.per_robot ? 0 : s.num_robots()); ++i) {
    const Robot& robot = s.robots[i];
    // The start in the scenario's frame, as every output prints positions (lat, lon: 1e-6 deg
    // is 0.1 m).
    const Eigen::Vector2d start = s.frame.FromPlane(robot.start);
    const std::string at = s.frame.is_geodetic()
                               ? fmt::format("{:.6f}, {:.6f}", start.x(), start.y())
                               : fmt::format("{}, {}", Trimmed(start.x()), Trimmed(start.y()));
    legend.push_back({[i, ink](const Canvas& c, double x, double y) {
                        FillCircle(c, {x + 14, y + 7}, 6.5, RobotColor(i), ink, 1.2);
                      },
                      compact ? fmt::format("{}: λ = {}", robot.name, RateLabel(robot.failure_rate))
                              : fmt::format("{}: start ({}), λ = {}", robot.name, at,
                                            RateLabel(robot.failure_rate))});
  }
  legend.push_back({[&style](const Canvas& c, double x, double y) {
                      DrawDestinationMarker(c, style, {x + 14, y + 7}, 6);
                    },
                    pick("destination, reward M", "destination")});
  if (decides) {
    legend.push_back(
        {[ink](const Canvas& c, double x, double y) {
           cairo_set_line_cap(c.cr(), CAIRO_LINE_CAP_ROUND);
           cairo_set_line_width(c.cr(), 4.5);
           c.SetColor(ink);
           StrokeLine(c, {x + 2, y + 7}, {x + 12, y + 7});
           cairo_set_line_width(c.cr(), 1.5);
           c.SetColor(ink.WithAlpha(0.45));
           StrokeLine(c, {x + 17, y + 7}, {x + 27, y + 7});
         },
         pick("waypoint path; thicker = more probable knowledge state", "waypoint path")});
  }
  if (has_branches) {
    legend.push_back({[ink](const Canvas& c, double x, double y) {
                        FillCircle(c, {x + 14, y + 7}, 4, ink, Color{1, 1, 1}, 1.0);
                      },
                      pick("Pj: where the robot is at checkpoint τj (most probable branch)",
                           "Pj: position at τj")});
  }
  if (options.show_reach_circles && decides) {
    legend.push_back({[ink](const Canvas& c, double x, double y) {
                        cairo_arc(c.cr(), x + 14, y + 7, 6.5, 0, 2 * std::numbers::pi);
                        cairo_set_line_width(c.cr(), 1.0);
                        c.SetColor(ink.WithAlpha(0.5));
                        cairo_stroke(c.cr());
                      },
                      pick("reach circle until the next checkpoint", "reach circle")});
  }
  legend.push_back(
      {[&style](const Canvas& c, double x, double y) { RouteSample(c, style, x, y, true); },
       needs.aggregated ? pick("a robot's routes to a destination, as one; % = summed chance "
                               "completed and reported",
                               "routes, % summed")
                        : pick("route at an outcome; % = chance it is completed and reported",
                               "route, % completed")});
  if (!plan.evaluation.finishes.empty()) {
    legend.push_back(
        {[&style](const Canvas& c, double x, double y) { RouteSample(c, style, x, y, false); },
         pick("sent to finish before the next checkpoint", "sent to finish")});
  }
  // The shading is explained at every size (issue 21: the column legend dropped it).
  if (shading) {
    for (LegendEntry& entry : PreferenceLegend(style, s, compact))
      legend.push_back(std::move(entry));
  }
  return legend;
}

// The box [lo, hi] of everything drawn, reach circles included, with a margin.
std::pair<Eigen::Vector2d, Eigen::Vector2d> PlanBounds(const Plan& plan,
                                                       const RenderOptions& options) {
  const Scenario& s = plan.scenario;
  const BeliefTree& tree = plan.tree;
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
    if (node.probability < options.min_probability) continue;
    for (int i = 0; i < s.num_robots(); ++i) {
      if (!Contains(node.alive, i)) continue;
      const Eigen::Vector2d at = PositionAt(s, tree, plan.policy, id, i);
      include(at, options.show_reach_circles && tree.FinishDestination(id, i) < 0
                      ? ReachRadius(s, tree, id, i)
                      : 0.0);
      include(plan.policy.waypoint(node.decision_index, i), 0);
    }
  }
  // Everything at one point (robots on their destinations): show a unit square around it.
  double span = (hi - lo).maxCoeff();
  if (!(span > 1e-9 * (1 + lo.cwiseAbs().maxCoeff()))) span = 1.0;
  lo -= Eigen::Vector2d::Constant(0.08 * span);
  hi += Eigen::Vector2d::Constant(0.08 * span);
  return {lo, hi};
}

// What every drawing step of the map needs.
struct PlanView {
  const Plan& plan;
  const RenderOptions& options;
  const Style& style;
  const Canvas& canvas;
  Axes axes;
  // The robot this map is about (RenderOptions::layout kPerRobot); -1: every robot.
  int robot = -1;

  bool Shows(int i) const { return robot < 0 || robot == i; }
  const Scenario& s() const { return plan.scenario; }
  const BeliefTree& tree() const { return plan.tree; }
  // Decision nodes at least options.min_probability likely.
  std::vector<int> ShownNodes() const {
    std::vector<int> shown;
    for (int id : plan.tree.decision_nodes()) {
      if (plan.tree.node(id).probability >= options.min_probability) shown.push_back(id);
    }
    return shown;
  }
  Eigen::Vector2d At(int node, int robot) const {
    return axes.ToScreen(PositionAt(plan.scenario, plan.tree, plan.policy, node, robot));
  }
  Eigen::Vector2d Waypoint(int node, int robot) const {
    return axes.ToScreen(plan.policy.waypoint(plan.tree.node(node).decision_index, robot));
  }
  Eigen::Vector2d Destination(int j) const {
    return axes.ToScreen(plan.scenario.destinations[j].position);
  }
  Rect TextSize(const std::string& text) const {
    return canvas.MeasureText(text, 0, 0, style.label_font, HAlign::kLeft, VAlign::kTop, true);
  }
};

// Robot i's way to knowledge state `node` and on to destination d (pixels): its positions at
// every checkpoint from its start, then d.
std::vector<Eigen::Vector2d> WayTo(const PlanView& v, int node, int i, int d) {
  std::vector<Eigen::Vector2d> way;
  for (int id = node; id >= 0; id = v.tree().node(id).parent) way.push_back(v.At(id, i));
  std::reverse(way.begin(), way.end());
  way.push_back(v.Destination(d));
  return way;
}

// Every arrow into a destination: the routes', then the finish orders' of the shown nodes.
std::vector<PlanArrow> Arrows(const PlanView& v, const std::vector<DrawnRoute>& routes) {
  std::vector<PlanArrow> arrows;
  auto add = [&](int node, int robot, int destination, bool finish) {
    PlanArrow arrow{robot, destination, finish, WayTo(v, node, robot, destination), {}};
    arrow.head = ArrowIntoDestination(arrow.way, v.style);
    arrows.push_back(std::move(arrow));
  };
  for (const DrawnRoute& route : routes) {
    if (v.Shows(route.robot)) add(route.node, route.robot, route.destination, false);
  }
  for (int id : v.ShownNodes()) {
    for (int i = 0; i < v.s().num_robots(); ++i) {
      const int d = v.tree().FinishDestination(id, i);
      if (v.Shows(i) && Contains(v.tree().node(id).alive, i) && d >= 0) add(id, i, d, true);
    }
  }
  return arrows;
}

// Where each robot can be at the next checkpoint, from every decision node.
void DrawReachCircles(const PlanView& v) {
  cairo_t* cr = v.canvas.cr();
  const double unit = v.axes.XScale();  // pixels per unit length
  for (int id : v.ShownNodes()) {
    const BeliefNode& node = v.tree().node(id);
    for (int i = 0; i < v.s().num_robots(); ++i) {
      if (!v.Shows(i) || !Contains(node.alive, i) || v.tree().FinishDestination(id, i) >= 0) {
        continue;
      }
      const Eigen::Vector2d c = v.At(id, i);
      cairo_new_sub_path(cr);
      cairo_arc(cr, c.x(), c.y(), ReachRadius(v.s(), v.tree(), id, i) * unit, 0,
                2 * std::numbers::pi);
      // Faint for unlikely knowledge states: big trees stack dozens of circles.
      v.canvas.SetColor(RobotColor(i).WithAlpha(0.06 * node.probability));
      cairo_fill_preserve(cr);
      cairo_set_line_width(cr, 1.0);
      v.canvas.SetColor(RobotColor(i).WithAlpha(0.12 + 0.48 * node.probability));
      cairo_stroke(cr);
    }
  }
}

// Routes at the outcomes: dashed arrows, the arrow head short of the destination marker.
void DrawRoutes(const PlanView& v, const std::vector<PlanArrow>& arrows) {
  cairo_t* cr = v.canvas.cr();
  for (const PlanArrow& arrow : arrows) {
    if (arrow.finish) continue;
    const Color color = RobotColor(arrow.robot);
    const Eigen::Vector2d& a = arrow.way[arrow.way.size() - 2];  // where the route starts
    const ArrowHeadGeometry& head = arrow.head;
    // The dashes run into the head; none when the head sits at or behind the route's start.
    if ((head.tip - a).dot(head.direction) > head.length) {
      const double dash[] = {6.0, 4.0};
      cairo_set_dash(cr, dash, 2, 0);
      cairo_set_line_width(cr, 1.5);
      cairo_set_line_cap(cr, CAIRO_LINE_CAP_BUTT);
      v.canvas.SetColor(color.WithAlpha(0.85));
      StrokeLine(v.canvas, a, head.tip - head.direction * (6 * head.length / v.style.arrow_head));
      cairo_set_dash(cr, nullptr, 0, 0);
    }
    DrawArrowHead(v.canvas, head.tip, head.direction, head.length, color.WithAlpha(0.9));
  }
}

// One stroke per decision node and alive robot, width and opacity growing with the node's
// probability, the finish orders' arrow heads, then a dot at every waypoint that is not a
// finish. The bevel join marks the segments (see render.h).
std::vector<DrawnSegment> DrawWaypointSegments(const PlanView& v,
                                               const std::vector<PlanArrow>& arrows) {
  std::vector<DrawnSegment> drawn;
  cairo_t* cr = v.canvas.cr();
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_BEVEL);
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
  const std::vector<bool> all_alive = AllAliveChain(v.tree());
  for (int id : v.ShownNodes()) {
    const BeliefNode& node = v.tree().node(id);
    for (int i = 0; i < v.s().num_robots(); ++i) {
      if (!v.Shows(i) || !Contains(node.alive, i)) continue;
      const Eigen::Vector2d a = v.At(id, i);
      const Eigen::Vector2d b = v.Waypoint(id, i);
      // The all-alive path solid and at least mid-width, however improbable it gets.
      const double p = node.probability;
      const double width = all_alive[id] ? std::max(2.4, 1.2 + 3.3 * p) : 1.2 + 3.3 * p;
      const double alpha = all_alive[id] ? 1.0 : 0.35 + 0.65 * p;
      cairo_set_line_width(cr, width);
      v.canvas.SetColor(RobotColor(i).WithAlpha(alpha));
      StrokeLine(v.canvas, a, b);
      drawn.push_back({id, i, width, alpha});
    }
  }
  for (const PlanArrow& arrow : arrows) {
    if (!arrow.finish) continue;  // (the arrows are this map's robots' already)
    DrawArrowHead(v.canvas, arrow.head.tip, arrow.head.direction, arrow.head.length,
                  RobotColor(arrow.robot));
  }
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_MITER);
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_BUTT);
  return drawn;
}

// A dot at every waypoint that is not a finish: those with a Pj label always, the others
// unless they would touch an earlier dot of the same robot (with many checkpoints the dots
// overlap, and their white outlines had covered the path).
void DrawWaypointDots(const PlanView& v, const std::vector<PlacedLabel>& labels) {
  struct Dot {
    Eigen::Vector2d at;
    int robot;
    double radius;
  };
  std::vector<Dot> drawn;
  auto draw = [&](const Dot& dot) {
    FillCircle(v.canvas, dot.at, dot.radius, RobotColor(dot.robot), Color{1, 1, 1}, 1.0);
    drawn.push_back(dot);
  };
  std::vector<Dot> others;
  for (int id : v.ShownNodes()) {
    const BeliefNode& node = v.tree().node(id);
    for (int i = 0; i < v.s().num_robots(); ++i) {
      if (!v.Shows(i) || !Contains(node.alive, i) || v.tree().FinishDestination(id, i) >= 0) {
        continue;
      }
      const Dot dot{v.Waypoint(id, i), i, 2.5 + 2.0 * node.probability};
      const bool labelled = std::any_of(labels.begin(), labels.end(), [&](const PlacedLabel& l) {
        return l.robot == i && l.dot && (*l.dot - dot.at).norm() < 1e-9;
      });
      if (labelled) {
        draw(dot);
      } else {
        others.push_back(dot);
      }
    }
  }
  for (const Dot& dot : others) {
    const bool touches = std::any_of(drawn.begin(), drawn.end(), [&](const Dot& d) {
      return d.robot == dot.robot && (d.at - dot.at).norm() < d.radius + dot.radius + 1.0;
    });
    if (!touches) draw(dot);
  }
}

// A completion probability to write on its route.
struct RouteLabel {
  int robot;
  int destination;
  Eigen::Vector2d from, to;
  double probability;
};

// Every route's and finish's label, most likely first so they get the best places.
std::vector<RouteLabel> RouteLabels(const PlanView& v, const std::vector<DrawnRoute>& routes) {
  std::vector<RouteLabel> labels;
  for (const DrawnRoute& route : routes) {
    if (!v.Shows(route.robot)) continue;
    labels.push_back({route.robot, route.destination, v.axes.ToScreen(route.from),
                      v.Destination(route.destination), route.completion_probability});
  }
  for (const Outcome& finish : v.plan.evaluation.finishes) {
    for (const Route& route : finish.routes) {
      if (!v.Shows(route.robot) || route.completion_probability < v.options.min_probability) {
        continue;
      }
      labels.push_back({route.robot, route.destination, v.At(finish.node, route.robot),
                        v.Destination(route.destination), route.completion_probability});
    }
  }
  // A chance that rounds to "0.0%" says nothing: its arrow is drawn, unlabelled.
  std::erase_if(labels, [](const RouteLabel& l) { return Percent(l.probability) == "0.0%"; });
  std::stable_sort(labels.begin(), labels.end(), [](const RouteLabel& a, const RouteLabel& b) {
    return a.probability > b.probability;
  });
  return labels;
}

// Destinations and robot starts (their names are labels); a robot starting on its destination
// stays visible on it.
void DrawStartsAndDestinations(const PlanView& v) {
  const Scenario& s = v.s();
  for (int j = 0; j < s.num_destinations(); ++j) {
    DrawDestinationMarker(v.canvas, v.style, v.Destination(j), v.style.destination_half);
  }
  std::vector<int> robots;
  for (int i = 0; i < s.num_robots(); ++i) {
    if (v.Shows(i)) robots.push_back(i);
  }
  for (const StartMarker& marker : StartMarkers(s, robots, v.axes, v.style.start_radius)) {
    DrawStartMarker(v.canvas, v.style, marker);
  }
}

// The labels' placer, with the markers of the starts and destinations and the arrow heads
// blocked.
LabelPlacer MarkerBlockingPlacer(const PlanView& v, const std::vector<PlanArrow>& arrows) {
  LabelPlacer placer;
  for (int i = 0; i < v.s().num_robots(); ++i) {
    if (!v.Shows(i)) continue;
    const Eigen::Vector2d c = v.axes.ToScreen(v.s().robots[i].start);
    placer.Block(Rect{c.x() - 8, c.y() - 8, 16, 16});
  }
  for (int j = 0; j < v.s().num_destinations(); ++j) {
    const Eigen::Vector2d c = v.Destination(j);
    placer.Block(Rect{c.x() - 8, c.y() - 8, 16, 16});
  }
  for (const PlanArrow& arrow : arrows) {
    // The box around the triangle DrawArrowHead fills.
    const ArrowHeadGeometry& head = arrow.head;
    const Eigen::Vector2d base = head.tip - head.length * head.direction;
    const Eigen::Vector2d side =
        0.4 * head.length * Eigen::Vector2d(-head.direction.y(), head.direction.x());
    const Eigen::Vector2d lo = head.tip.cwiseMin(base - side).cwiseMin(base + side);
    const Eigen::Vector2d hi = head.tip.cwiseMax(base - side).cwiseMax(base + side);
    placer.Block(Rect{lo.x(), lo.y(), hi.x() - lo.x(), hi.y() - lo.y()});
  }
  return placer;
}

// Places the labels of the plan figure: no label overlaps another or leaves the map (one that
// finds no room is left out), in turn: the robots' and destinations' names, the three most
// probable routes' completion probabilities, the waypoints' Pj, the other routes' (most
// probable first).
class PlanLabeller {
 public:
  PlanLabeller(const PlanView& v, const std::vector<DrawnRoute>& routes,
               const std::vector<PlanArrow>& arrows, const std::vector<std::vector<int>>& branches)
      : v_(v), placer_(MarkerBlockingPlacer(v, arrows)), routes_(RouteLabels(v, routes)) {
    for (const RouteLabel& label : routes_) {
      lines_.emplace_back(label.from, label.to);
      line_robots_.push_back(label.robot);
    }
    for (int id : v.ShownNodes()) {
      for (int i = 0; i < v.s().num_robots(); ++i) {
        if (v.Shows(i) && Contains(v.tree().node(id).alive, i)) {
          lines_.emplace_back(v.At(id, i), v.Waypoint(id, i));
          line_robots_.push_back(i);
          if (v.tree().FinishDestination(id, i) < 0) dots_.push_back(v.Waypoint(id, i));
        }
      }
    }
    for (int i = 0; i < v.s().num_robots(); ++i) {
      if (v.Shows(i)) marks_.push_back(v.axes.ToScreen(v.s().robots[i].start));
    }
    marks_.insert(marks_.end(), dots_.begin(), dots_.end());
    for (int i = 0; i < v.s().num_robots(); ++i) {
      if (v.Shows(i)) markers_.push_back(v.axes.ToScreen(v.s().robots[i].start));
    }
    for (int j = 0; j < v.s().num_destinations(); ++j) markers_.push_back(v.Destination(j));
    Names();
    const std::size_t first = std::min(kRoutesFirst, Budget());
    for (std::size_t k = 0; k < first; ++k) Route(k);
    Branches(branches);
    for (std::size_t k = first; k < Budget(); ++k) Route(k);
  }

  std::vector<PlacedLabel> Take() { return std::move(labels_); }
  const std::vector<Eigen::Vector2d>& dots() const { return dots_; }
  const std::vector<Eigen::Vector2d>& markers() const { return markers_; }
  std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> arrows() const {
    return {lines_.begin(), lines_.begin() + static_cast<std::ptrdiff_t>(routes_.size())};
  }
  std::vector<int> arrow_robots() const {
    return {line_robots_.begin(),
            line_robots_.begin() + static_cast<std::ptrdiff_t>(routes_.size())};
  }

 private:
  // The most probable routes come before the waypoints, so that crowded figures keep them.
  static constexpr std::size_t kRoutesFirst = 3;
  // The few most probable routes may move off their route to find room.
  static constexpr std::size_t kAlwaysLabelled = 8;
  static constexpr std::size_t kMaxLinesChecked = 4000;  // beyond, placement would get slow

  std::size_t Budget() const {
    return std::min(routes_.size(),
                    static_cast<std::size_t>(std::max(0, v_.options.max_route_labels)));
  }

  PlacedLabel* Add(std::string text, const std::optional<Rect>& box, const Color& color,
                   std::optional<Color> frame = std::nullopt, int robot = -1) {
    if (!box) return nullptr;
    labels_.push_back(
        {std::move(text), *box, color, frame, robot, std::nullopt, std::nullopt, std::nullopt});
    return &labels_.back();
  }

  // Distance from `p` to the nearest point of `box`.
  static double BoxDistance(const Rect& box, const Eigen::Vector2d& p) {
    const double dx = std::max({box.x - p.x(), 0.0, p.x() - box.right()});
    const double dy = std::max({box.y - p.y(), 0.0, p.y() - box.bottom()});
    return std::hypot(dx, dy);
  }
  // A waypoint's label must be nearer its own dot than any other start or dot (dots within a
  // few pixels of it are one blot to the eye), or it names the wrong waypoint.
  bool NearestToOwn(const Rect& box, const Eigen::Vector2d& own) const {
    constexpr double kSamePlace = 4.0;
    const double mine = BoxDistance(box, own);
    for (const Eigen::Vector2d& q : marks_) {
      if ((q - own).norm() > kSamePlace && BoxDistance(box, q) <= mine) return false;
    }
    return true;
  }

  // A name must be nearer its own marker than any other start or destination (markers within a
  // few pixels of it are one place).
  bool NearestToOwnMarker(const Rect& box, const Eigen::Vector2d& own) const {
    constexpr double kSamePlace = 4.0;
    const double mine = BoxDistance(box, own);
    for (const Eigen::Vector2d& q : markers_) {
      if ((q - own).norm() > kSamePlace && BoxDistance(box, q) <= mine) return false;
    }
    return true;
  }

  void Names() {
    const Scenario& s = v_.s();
    const double half = v_.style.destination_half;
    // A robot's own map is titled with its name; it names only the destinations its routes
    // go to, by name (the small maps have no room for every name and reward).
    const bool own_map = v_.robot >= 0;
    for (int i = 0; i < (own_map ? 0 : s.num_robots()); ++i) {
      const Eigen::Vector2d c = v_.axes.ToScreen(s.robots[i].start);
      const std::string& name = s.robots[i].name;
      const Rect size = v_.TextSize(name);
      std::vector<Rect> candidates = {
          {c.x() - size.w / 2 - 1, c.y() - v_.style.start_radius - 4 - size.h, size.w + 2, size.h}};
      for (const Rect& r : AroundPoint(c, size.w + 2, size.h, 8)) candidates.push_back(r);
      std::optional<Rect> box = placer_.TryPlaceStrict(
          candidates, v_.axes.area, [&](const Rect& b) { return NearestToOwnMarker(b, c); });
      if (PlacedLabel* label =
              Add(name, box, RobotColor(i).Mix(v_.style.ink, 0.35), std::nullopt, i)) {
        label->mark = c;
      }
    }
    for (int j = 0; j < s.num_destinations(); ++j) {
      const Destination& d = s.destinations[j];
      if (own_map && std::none_of(routes_.begin(), routes_.end(),
                                  [&](const RouteLabel& r) { return r.destination == j; })) {
        continue;
      }
      const Eigen::Vector2d c = v_.Destination(j);
      std::string text = own_map ? d.name : fmt::format("{}  M = {}", d.name, Trimmed(d.reward));
      const Rect size = v_.TextSize(text);
      std::vector<Rect> candidates = {
          {c.x() - size.w / 2, c.y() + half + 4, size.w, size.h},
          {c.x() - size.w / 2, c.y() - half - 4 - size.h, size.w, size.h}};
      for (const Rect& r : AroundPoint(c, size.w, size.h, 10)) candidates.push_back(r);
      // Nearest its own marker, or it names another (issue 21: names drifted between markers).
      std::optional<Rect> box = placer_.TryPlaceStrict(
          candidates, v_.axes.area, [&](const Rect& b) { return NearestToOwnMarker(b, c); });
      if (PlacedLabel* label = Add(std::move(text), box, v_.style.ink)) label->mark = c;
    }
  }

  // "P j" beside the waypoints of each robot's most probable branch, j the checkpoint the robot
  // is there at (the thesis' P0 is P1 here: "P0 = waypoint at checkpoint 1" read as off by one):
  // every n-th and the last; robots take turns, each one's first and last before the others.
  void Branches(const std::vector<std::vector<int>>& branches) {
    // Automatic: about this many labels per robot, so that large k does not pile them up.
    constexpr std::size_t kAutomaticLabels = 8;
    std::vector<std::vector<int>> queues(v_.s().num_robots());
    std::size_t longest = 0;
    for (int i = 0; i < v_.s().num_robots(); ++i) {
      if (!v_.Shows(i)) continue;
      const std::size_t n = branches[i].size();
      const std::size_t every =
          v_.options.label_every > 0
              ? static_cast<std::size_t>(v_.options.label_every)
              : std::max<std::size_t>(1, (n + kAutomaticLabels - 1) / kAutomaticLabels);
      std::vector<int>& queue = queues[i];
      for (std::size_t at = 0; at < n; ++at) {
        const int id = branches[i][at];
        if ((at % every == 0 || at + 1 == n) &&
            v_.tree().node(id).probability >= v_.options.min_probability) {
          queue.push_back(id);
        }
      }
      if (queue.size() > 2) std::rotate(queue.begin() + 1, queue.end() - 1, queue.end());
      longest = std::max(longest, queue.size());
    }
    for (std::size_t rank = 0; rank < longest; ++rank) {
      for (int i = 0; i < v_.s().num_robots(); ++i) {
        if (rank >= queues[i].size()) continue;
        const int id = queues[i][rank];
        const Eigen::Vector2d c = v_.Waypoint(id, i);
        std::string text = fmt::format("P{}", v_.tree().node(id).checkpoint + 1);
        const Rect size = v_.TextSize(text);
        const auto placed =
            placer_.TryPlaceStrict(AroundPoint(c, size.w, size.h, 4), v_.axes.area,
                                   [&](const Rect& box) { return NearestToOwn(box, c); });
        if (PlacedLabel* label = Add(std::move(text), placed, RobotColor(i).Mix(v_.style.ink, 0.35),
                                     std::nullopt, i)) {
          label->dot = c;
        }
      }
    }
  }

  // Route k's completion probability, on its route, nearer it than any other line (or it reads
  // as theirs); the most probable ones may move off their route to find room.
  void Route(std::size_t k) {
    const RouteLabel& label = routes_[k];
    auto unambiguous = [&](const Rect& box) {
      if (lines_.size() > kMaxLinesChecked) return true;
      const Eigen::Vector2d centre(box.x + box.w / 2, box.y + box.h / 2);
      const double own = DistanceToSegment(centre, label.from, label.to);
      for (std::size_t other = 0; other < lines_.size(); ++other) {
        // The robot's own path into the route reads as the same robot's: not a rival.
        if (other >= routes_.size() && line_robots_[other] == label.robot) continue;
        if (other != k &&
            DistanceToSegment(centre, lines_[other].first, lines_[other].second) <= own) {
          return false;
        }
      }
      return true;
    };
    std::string text = Percent(label.probability);
    const Rect size = v_.TextSize(text);
    const std::vector<Rect> candidates = AlongSegment(label.from, label.to, size.w + 8, size.h + 3);
    // Only where it reads as this route's (issue 21: at column size boxes drifted among other
    // robots' arrows); the most probable may move a little off their route to find room.
    // A map's most probable route searches farther (a small per-robot map had no room on its
    // short arrows, and wrote no percentage at all).
    const std::optional<Rect> placed =
        k < kAlwaysLabelled
            ? placer_.TryPlaceStrict(candidates, v_.axes.area, unambiguous, k == 0 ? 14 : 6)
            : placer_.TryPlace(candidates, v_.axes.area, unambiguous);
    if (placed && !unambiguous(*placed)) return;
    const Color color = RobotColor(label.robot);
    if (PlacedLabel* added = Add(std::move(text), placed, color.Mix(v_.style.ink, 0.45),
                                 color.WithAlpha(0.8), label.robot)) {
      added->arrow = std::pair{label.from, label.to};
    }
  }

  const PlanView& v_;
  LabelPlacer placer_;
  std::vector<RouteLabel> routes_;
  // Every line a route label could be mistaken for: the routes and the waypoint segments.
  std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> lines_;
  std::vector<int> line_robots_;  // whose line each is
  // The waypoint dots drawn; and those with the robots' starts (what a Pj could be taken for).
  std::vector<Eigen::Vector2d> dots_;
  std::vector<Eigen::Vector2d> marks_;
  // The starts and destinations drawn (what a name could be taken for).
  std::vector<Eigen::Vector2d> markers_;
  std::vector<PlacedLabel> labels_;
};

void DrawLabels(const PlanView& v, const std::vector<PlacedLabel>& labels) {
  for (const PlacedLabel& label : labels) {
    if (label.frame) {
      v.canvas.DrawLabel(label.text, label.box, v.style.label_font, label.color, *label.frame);
    } else {
      v.canvas.DrawText(label.text, label.box.x + label.box.w / 2, label.box.y, v.style.label_font,
                        label.color, HAlign::kCenter, VAlign::kTop, true);
    }
  }
}

// Everything the map is laid out from: what is drawn, the legend, where the map goes.
struct PlanScene {
  std::vector<DrawnRoute> routes;
  bool aggregated = false;  // routes one per robot and destination
  std::vector<std::vector<int>> branches;
  bool shading = false;
  std::vector<LegendEntry> legend;
  int legend_wanted = 0;  // entries of the compact legend, before any were dropped to fit
  MapLayout layout;
  // One map per panel: the whole plan (robot -1), or one per robot in `columns` columns.
  std::vector<int> panel_robots;
  std::vector<Axes> panel_axes;
  int columns = 1;
};

bool PerRobotLayout(const Plan& plan, const RenderOptions& options) {
  const int n = plan.scenario.num_robots();
  switch (options.layout) {
    case RenderOptions::PlanLayout::kSingle:
      return false;
    case RenderOptions::PlanLayout::kPerRobot:
      return n > 1;
    case RenderOptions::PlanLayout::kAuto:
      break;
  }
  return n >= RenderOptions::kPerRobotFrom;
}

std::string PanelTitle(const Robot& robot) {
  return fmt::format("{}  (λ = {})", robot.name, RateLabel(robot.failure_rate));
}

// Room above each per-robot map for its title, and between the maps.
constexpr double kPanelTitle = 16.0;
constexpr double kPanelGap = 10.0;

// `count` maps of data extent `extent` in `area`: the number of columns that draws them at the
// largest scale, and the maps (titles above each).
// Maps narrower than `min_width` (their titles) are not considered.
std::pair<int, std::vector<Rect>> PanelGrid(const Rect& area, int count,
                                            const Eigen::Vector2d& extent, double min_width) {
  int best_columns = 1;
  double best_scale = -1.0;
  for (int columns = 1; columns <= count; ++columns) {
    const int rows = (count + columns - 1) / columns;
    const double w = (area.w - (columns - 1) * kPanelGap) / columns;
    if (columns > 1 && w < min_width) break;
    const double h = (area.h - (rows - 1) * kPanelGap) / rows - kPanelTitle;
    const double scale = std::min(w / extent.x(), h / extent.y());
    if (scale > best_scale) {
      best_scale = scale;
      best_columns = columns;
    }
  }
  const int rows = (count + best_columns - 1) / best_columns;
  const double w = (area.w - (best_columns - 1) * kPanelGap) / best_columns;
  const double h = (area.h - (rows - 1) * kPanelGap) / rows - kPanelTitle;
  std::vector<Rect> panels;
  for (int k = 0; k < count; ++k) {
    const int row = k / best_columns;
    const int column = k % best_columns;
    panels.push_back({area.x + column * (w + kPanelGap),
                      area.y + row * (h + kPanelTitle + kPanelGap) + kPanelTitle, w, h});
  }
  return {best_columns, panels};
}

// Data bounds [lo, hi] grown so that, on maps of `area`'s size, a name fits under every
// destination and above every start (issue 21: on small maps the names had no room by their
// markers and drifted between them).
// Per-robot maps name no robot (their titles do), so they need no room above the starts. The
// room costs at most a third of the scale (a name left out reads better than a squashed map).
std::pair<Eigen::Vector2d, Eigen::Vector2d> RoomForNames(const Canvas& canvas, const Style& style,
                                                         const Scenario& s, const Rect& area,
                                                         bool robot_names,
                                                         const std::vector<int>& named,
                                                         Eigen::Vector2d lo, Eigen::Vector2d hi) {
  if (s.num_destinations() == 0 && s.num_robots() == 0) return {lo, hi};
  const double text_h =
      canvas.MeasureText("d1", 0, 0, style.label_font, HAlign::kLeft, VAlign::kTop, true).h;
  const double below = style.destination_half + 4 + text_h + 2;  // pixels under a destination
  const double above = style.start_radius + 4 + text_h + 2;      // and over a start
  double lowest = std::numeric_limits<double>::infinity();
  double highest = -lowest;
  for (int j : named) lowest = std::min(lowest, s.destinations[j].position.y());
  if (robot_names) {
    for (const Robot& r : s.robots) highest = std::max(highest, r.start.y());
  }
  const double natural = EqualScaleAxes(area, lo, hi).XScale();  // pixels per unit
  Eigen::Vector2d grown_lo = lo;
  Eigen::Vector2d grown_hi = hi;
  // The scale shrinks as the bounds grow: a few rounds settle it.
  for (int round = 0; round < 4; ++round) {
    const double scale =
        std::max(EqualScaleAxes(area, grown_lo, grown_hi).XScale(), (2.0 / 3.0) * natural);
    if (std::isfinite(lowest)) grown_lo.y() = std::min(lo.y(), lowest - below / scale);
    if (std::isfinite(highest)) grown_hi.y() = std::max(hi.y(), highest + above / scale);
  }
  return {grown_lo, grown_hi};
}

// The maps are at least as wide as their robots' names (a title without its rate when the rate
// does not fit), and half again as a percentage box (narrower maps had no room for one beside
// its arrow).
double MinPanelWidth(const Canvas& canvas, const Style& style, const Scenario& s) {
  double title_width = 0.0;
  for (int i = 0; i < s.num_robots(); ++i) {
    title_width = std::max(title_width, canvas.MeasureText(s.robots[i].name, 0, 0, style.label_font,
                                                           HAlign::kLeft, VAlign::kTop, true)
                                                .w +
                                            6);
  }
  return std::max(
      title_width,
      1.5 * (canvas.MeasureText("00.00%", 0, 0, style.label_font, HAlign::kLeft, VAlign::kTop, true)
                 .w +
             8));
}

// The extent the legend is placed against: the data's, or per robot the grid of maps' (the
// legend goes where it leaves the grid the most room).
Eigen::Vector2d LegendExtent(const Canvas& canvas, const Style& style, const Scenario& s,
                             const Eigen::Vector2d& data, bool per_robot, double min_width) {
  if (!per_robot) return data;
  const Rect guess{0, 0, canvas.width() - style.plan.left - style.plan.right,
                   canvas.height() - style.plan.top - style.plan.bottom};
  const auto [columns, panels] = PanelGrid(guess, s.num_robots(), data, min_width);
  const int rows = (s.num_robots() + columns - 1) / columns;
  // (a tenth more for the gaps and titles)
  return 1.1 * Eigen::Vector2d(columns * data.x(), rows * data.y());
}

// The legend and where it and the map go: the full legend if it fits on the canvas, else the
// compact one, else as much of it as fits.
void FitPlanLegend(const Canvas& canvas, const Plan& plan, const RenderOptions& options,
                   const Style& style, const LegendNeeds& needs, const Eigen::Vector2d& extent,
                   PlanScene* scene) {
  std::vector<LegendEntry>& legend = scene->legend;
  legend = PlanLegend(plan, options, style, needs, false);
  // Per robot the legend goes under the grid: beside it, it left a column too narrow for
  // more than one map.
  const int under = needs.per_robot ? (canvas.width() >= 800 ? 3 : 2) : 0;
  MapLayout& layout = scene->layout;
  layout = LayOutMapAndLegend(canvas, style, legend, extent, under);
  auto fits = [&] { return layout.legend.bottom() <= canvas.height() - 4.0; };
  // The full legend also gives way to the compact one when it would take over a quarter of the
  // figure (issue 21).
  const double quarter = 0.25 * static_cast<double>(canvas.width()) * canvas.height();
  if (!fits() || layout.legend.w * layout.legend.h > quarter) {
    legend = PlanLegend(plan, options, style, needs, true);
    layout = LayOutMapAndLegend(canvas, style, legend, extent, under);
  }
  scene->legend_wanted = static_cast<int>(legend.size());
  // At most a quarter of the figure for the legend (issue 21: 25-45% at column size): more
  // columns under the map when the default layout takes more.
  auto area = [](const MapLayout& l) { return l.legend.w * l.legend.h; };
  for (int columns : {3, 4}) {
    if (area(layout) <= quarter) break;
    const MapLayout wider = LayOutMapAndLegend(canvas, style, legend, extent, columns);
    if (wider.legend.bottom() <= canvas.height() - 4.0 && wider.map.h > 60 &&
        area(wider) < area(layout)) {
      layout = wider;
    }
  }
  while (!fits() && legend.size() > 1) {
    legend.pop_back();
    layout = LayOutMapAndLegend(canvas, style, legend, extent, under);
  }
}

// The maps' axes: one map of the whole plan, or one per robot in a grid.
void PlaceMaps(const Canvas& canvas, const Style& style, const Scenario& s, bool per_robot,
               const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, double min_width,
               PlanScene* scene) {
  const Rect& map = scene->layout.map;
  if (!per_robot) {
    std::vector<int> all(s.num_destinations());
    std::iota(all.begin(), all.end(), 0);
    const auto [room_lo, room_hi] = RoomForNames(canvas, style, s, map, true, all, lo, hi);
    scene->panel_robots = {-1};
    scene->panel_axes = {EqualScaleAxes(map, room_lo, room_hi)};
    return;
  }
  const Eigen::Vector2d data = (hi - lo).cwiseMax(1e-9);
  const auto [columns, panels] = PanelGrid(map, s.num_robots(), data, min_width);
  scene->columns = columns;
  // Every map shows the whole plane at one scale (maps cropped to their robot's part had
  // arrows too short to carry a percentage at column size), with room for the names of the
  // destinations any robot's routes go to.
  std::vector<int> named;
  for (const DrawnRoute& route : scene->routes) named.push_back(route.destination);
  const auto [room_lo, room_hi] =
      RoomForNames(canvas, style, s, panels.front(), false, named, lo, hi);
  for (int i = 0; i < s.num_robots(); ++i) {
    scene->panel_robots.push_back(i);
    scene->panel_axes.push_back(EqualScaleAxes(panels[i], room_lo, room_hi));
  }
}

// `style` must outlive the scene (its legend draws with it).
PlanScene LayOutPlan(const Canvas& canvas, const Plan& plan, const RenderOptions& options,
                     const Style& style) {
  const Scenario& s = plan.scenario;
  PlanScene scene;
  scene.routes = MergedRoutes(plan, options, &scene.aggregated);
  scene.branches = MostProbableBranches(plan);
  const auto [lo, hi] = PlanBounds(plan, options);
  scene.shading = options.show_hyperbola && s.num_destinations() >= 2 && s.num_robots() > 0;
  LegendNeeds needs;
  needs.shading = scene.shading;
  needs.has_branches = std::any_of(scene.branches.begin(), scene.branches.end(),
                                   [](const std::vector<int>& b) { return !b.empty(); });
  needs.aggregated = scene.aggregated;
  needs.per_robot = PerRobotLayout(plan, options);
  const Eigen::Vector2d data = (hi - lo).cwiseMax(1e-9);
  const double min_width = needs.per_robot ? MinPanelWidth(canvas, style, s) : 0.0;
  const Eigen::Vector2d extent = LegendExtent(canvas, style, s, data, needs.per_robot, min_width);
  FitPlanLegend(canvas, plan, options, style, needs, extent, &scene);
  PlaceMaps(canvas, style, s, needs.per_robot, lo, hi, min_width, &scene);
  return scene;
}

}  // namespace

PlanLabels PlacePlanLabels(const Canvas& canvas, const Plan& plan, const RenderOptions& options) {
  const Style style = FigureStyle(options);
  const PlanScene scene = LayOutPlan(canvas, plan, options, style);
  PlanLabels placed;
  placed.map = scene.layout.map;
  placed.routes_aggregated = scene.aggregated;
  for (std::size_t p = 0; p < scene.panel_robots.size(); ++p) {
    const PlanView v{plan, options, style, canvas, scene.panel_axes[p], scene.panel_robots[p]};
    std::vector<PlacedLabel> labels =
        PlanLabeller(v, scene.routes, Arrows(v, scene.routes), scene.branches).Take();
    placed.labels.insert(placed.labels.end(), labels.begin(), labels.end());
  }
  return placed;
}

std::vector<PlanArrow> PlacePlanArrows(const Canvas& canvas, const Plan& plan,
                                       const RenderOptions& options) {
  const Style style = FigureStyle(options);
  const PlanScene scene = LayOutPlan(canvas, plan, options, style);
  std::vector<PlanArrow> arrows;
  for (std::size_t p = 0; p < scene.panel_robots.size(); ++p) {
    const PlanView v{plan, options, style, canvas, scene.panel_axes[p], scene.panel_robots[p]};
    for (PlanArrow& arrow : Arrows(v, scene.routes)) arrows.push_back(std::move(arrow));
  }
  return arrows;
}

void DrawPlanFigure(const Canvas& canvas, const Plan& plan, const RenderOptions& options,
                    PlanLabels* drawn) {
  const Style style = FigureStyle(options);
  const Scenario& s = plan.scenario;
  const PlanScene scene = LayOutPlan(canvas, plan, options, style);
  PlanLabels all;
  all.map = scene.layout.map;
  all.routes_aggregated = scene.aggregated;
  const int count = static_cast<int>(scene.panel_robots.size());
  cairo_t* cr = canvas.cr();
  for (int p = 0; p < count; ++p) {
    const PlanView v{plan, options, style, canvas, scene.panel_axes[p], scene.panel_robots[p]};
    const Rect& map = v.axes.area;
    // Small maps get fewer ticks; only the outer ones are written.
    const int ticks = count > 1 ? 4 : 8;
    const std::vector<double> x_ticks = NiceTicks(v.axes.x_min, v.axes.x_max, ticks);
    const std::vector<double> y_ticks = NiceTicks(v.axes.y_min, v.axes.y_max, ticks);
    const bool bottom_row = p + scene.columns >= count;
    const bool left_column = p % scene.columns == 0;

    if (scene.shading) DrawPreferenceShading(canvas, style, v.axes, s);
    DrawGrid(canvas, v.axes, x_ticks, y_ticks);
    cairo_save(cr);
    cairo_rectangle(cr, map.x, map.y, map.w, map.h);
    cairo_clip(cr);
    const std::vector<PlanArrow> arrows = Arrows(v, scene.routes);
    if (options.show_reach_circles) DrawReachCircles(v);
    DrawRoutes(v, arrows);
    std::vector<DrawnSegment> segments = DrawWaypointSegments(v, arrows);
    PlanLabeller labeller(v, scene.routes, arrows, scene.branches);
    PlanPanel panel{v.robot,
                    map,
                    {},
                    labeller.dots(),
                    labeller.arrows(),
                    std::move(segments),
                    labeller.markers(),
                    labeller.arrow_robots()};
    panel.labels = labeller.Take();
    DrawWaypointDots(v, panel.labels);
    DrawStartsAndDestinations(v);
    DrawLabels(v, panel.labels);
    cairo_restore(cr);
    DrawFrame(canvas, v.axes, bottom_row ? x_ticks : std::vector<double>{},
              left_column ? y_ticks : std::vector<double>{}, bottom_row ? "x" : "",
              left_column ? "y" : "");
    if (v.robot >= 0) {
      const Robot& robot = s.robots[v.robot];
      const std::string full = PanelTitle(robot);
      const bool fits =
          canvas.MeasureText(full, 0, 0, style.label_font, HAlign::kLeft, VAlign::kTop, true).w <=
          map.w - 4;
      canvas.DrawText(fits ? full : robot.name, map.x + 2, map.y - 3, style.label_font,
                      RobotColor(v.robot).Mix(style.ink, 0.35), HAlign::kLeft, VAlign::kBottom,
                      true);
    }
    all.labels.insert(all.labels.end(), panel.labels.begin(), panel.labels.end());
    all.dots.insert(all.dots.end(), panel.dots.begin(), panel.dots.end());
    all.arrows.insert(all.arrows.end(), panel.arrows.begin(), panel.arrows.end());
    all.panels.push_back(std::move(panel));
  }

  DrawTitle(
      canvas, style,
      TitleText(options, fmt::format("{}: expected reward {:.4f}", s.name.empty() ? "plan" : s.name,
                                     plan.evaluation.expected_reward)),
      PlanSubtitle(s));
  all.legend = DrawLegend(canvas, scene.legend, scene.layout.legend.x, scene.layout.legend.y,
                          scene.layout.legend.w, scene.layout.legend_columns);
  all.legend_entries = static_cast<int>(scene.legend.size());
  all.legend_wanted = scene.legend_wanted;
  for (const LegendEntry& entry : scene.legend) all.legend_labels.push_back(entry.label);
  if (drawn != nullptr) *drawn = std::move(all);
}

}  // namespace hedge::internal

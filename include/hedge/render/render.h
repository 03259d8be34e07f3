// Figures of plans, sweeps and Monte Carlo convergence, drawn with Cairo: one drawing code gives
// SVG, PNG and PDF (docs/figures.md).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "hedge/planner.h"
#include "hedge/sweep.h"

namespace hedge {

enum class ImageFormat {
  kSvg,
  kPng,
  kPdf,
};
std::string_view ToString(ImageFormat format);
// Inverse of ToString ("svg", "png", "pdf"); throws std::invalid_argument naming the text.
ImageFormat ParseImageFormat(std::string_view text);
// The format named by the path's extension (case-insensitive); throws std::invalid_argument
// naming the extension (or its absence) and the path otherwise.
ImageFormat ImageFormatFromPath(const std::string& path);

struct RenderOptions {
  // Image size in pixels (PNG, SVG) or points, 1/72 inch (PDF). The defaults fit a journal
  // column at 300 dpi roughly 3 inches wide.
  int width = 900;
  int height = 700;
  // Multiplies every font, line and margin: the figure is laid out at width / font_scale x
  // height / font_scale units, at least 480 x 360 (so 0.5 allows a 252 x 180 pt PDF, a
  // journal column; 2 makes a 1800 x 1400 PNG read like the default at twice the resolution).
  double font_scale = 1.0;
  // Shade where a lone robot prefers each destination (thesis eq. (17); with more than two
  // destinations each point is tinted by the destination it prefers).
  bool show_hyperbola = true;
  // Draw each robot's reach circle around its position at every decision node.
  bool show_reach_circles = true;
  // Unset: the scenario's name and the expected reward (plans), or a generic caption. Empty:
  // no title and no subtitle (the map gets the room).
  std::optional<std::string> title;
  // Plans: knowledge states less probable than this draw no segment, reach circle or waypoint,
  // and routes completed less often than this no arrow or label. 0 draws everything.
  double min_probability = 0.0;
  // At most this many routes get their completion probability written, most probable first;
  // beyond the first 8 a label that finds no free place is left out. Large trees have hundreds
  // of routes: raise it for a poster, lower it for a thumbnail.
  int max_route_labels = 24;
  // Write "Pj" at every n-th waypoint of each robot's most probable branch (and its last).
  // 0: as many as keep about 8 labels per robot, so that large k does not pile them up.
  int label_every = 0;

  // Plans: how the routes at the outcomes are drawn. kEach: one dashed arrow per robot, start
  // and destination (routes sharing all three are one arrow). kPerDestination: one arrow per
  // robot and destination, labelled with the summed completion chance, drawn from the start
  // of its most probable route; those summing to less than min_route_probability are left
  // out. kAuto: kEach up to kMaxEachRouteArrows arrows, else kPerDestination (a 1,024-checkpoint
  // plan has a route from every checkpoint: 1,024 arrows hid the path under them).
  enum class RouteArrows { kAuto, kEach, kPerDestination };
  RouteArrows route_arrows = RouteArrows::kAuto;
  static constexpr int kMaxEachRouteArrows = 32;
  double min_route_probability = 0.01;
  // Plans: kSingle draws one map; kPerRobot one small map per robot (its segments, reach
  // circles, routes and labels over every destination), same scale, one legend; kAuto is
  // kPerRobot from kPerRobotFrom robots on: measured over random plans of 3-8 robots, one map
  // writes as many labels and shows 1.3-5.2 times the route length clear of other robots' at
  // column, two-column and default size (docs/figures.md); from 9 robots the 8 robot colours
  // repeat, and on one map two robots' routes would read as one's.
  enum class PlanLayout { kAuto, kSingle, kPerRobot };
  PlanLayout layout = PlanLayout::kAuto;
  static constexpr int kPerRobotFrom = 9;

  // False (with the reason in *why) if some option is out of range.
  bool IsValid(std::string* why) const;
};

// The plan figure (thesis Figures 5, 7, 9, 14): destinations with names and rewards, robot
// starts, reach circles, every decision node's waypoint segment (width and opacity grow with
// the node's probability), finish orders and every outcome's route as a dashed arrow labelled
// with its completion probability, and with two destinations the hyperbola shading.
//
// Every decision-node segment (robot at the node -> its waypoint, or its destination when it is
// sent to finish) is its own stroke and the only one drawn with a bevel line join, so a program
// can find them in the SVG (`stroke-linejoin:bevel`): one per decision node and alive robot.
// Routes that share robot, start and destination are drawn once with their completion
// probabilities added (in experiment 1 r2 reaches d2 50% of the time, whoever else lives).
//
// Throws std::invalid_argument for invalid options and std::runtime_error if Cairo fails.
std::string RenderPlanToString(const Plan& plan, const RenderOptions& options, ImageFormat format);
// As above, written to `path` in the format of its extension. The image is rendered in memory
// and written to a temporary file beside `path`, then renamed: a failure (unknown extension,
// unwritable path) throws and leaves no file behind.
void RenderPlan(const Plan& plan, const RenderOptions& options, const std::string& path);

// One curve of the convergence figure: the running average of a simulated policy's reward.
struct ConvergenceSeries {
  std::string label;
  // (number of trials, running average after that many trials), trials increasing and >= 1.
  std::vector<std::pair<std::int64_t, double>> points;
  // The policy's exact expected reward, drawn as a horizontal line in the series' colour.
  std::optional<double> exact;
  // The standard deviation of one trial's reward: drawn as the band average +- sd / sqrt(n),
  // one standard error of the running average after n trials.
  std::optional<double> standard_deviation;
};

// Running averages against the number of trials on a log-scaled axis, each exact expected
// reward as a dotted horizontal line (thesis Figures 6, 8, 10), each series solid in its own
// colour (12; beyond, dash-dotted), with its standard error band; series with the same points
// and exact value are drawn once, their labels joined by " = " in one legend entry; the legend
// sits beside or under the plot. The first trials are wildly noisy: the
// y axis is fitted to the exact values and the points from trial max(10, N / 1000) on (N the
// longest series), earlier points are clipped. Long series are thinned to what a pixel shows.
// Throws std::invalid_argument for no series, an empty or non-increasing series, or invalid
// options.
std::string RenderConvergenceToString(const std::vector<ConvergenceSeries>& series,
                                      const RenderOptions& options, ImageFormat format);
void RenderConvergence(const std::vector<ConvergenceSeries>& series, const RenderOptions& options,
                       const std::string& path);

// The sweep figure (thesis Figure 13): on the left the watched robot's start, reach circle and
// its first waypoint for every swept value (coloured by the value) over the hyperbola shading;
// on the right the expected reward and the waypoint's angle around the start against the
// value. A jump of the waypoint breaks the angle curve and is marked. Throws
// std::invalid_argument for a sweep without points or invalid options.
std::string RenderSweepToString(const SweepResult& sweep, const RenderOptions& options,
                                ImageFormat format);
void RenderSweep(const SweepResult& sweep, const RenderOptions& options, const std::string& path);

}  // namespace hedge

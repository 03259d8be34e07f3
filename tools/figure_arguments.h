// The figure options of every command that draws (render, sweep, simulate/compare --plot,
// schedule -o): one definition of --width, --height, --font-scale and --title, and the plan
// figures' own options for render and sweep.
#pragma once

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <optional>
#include <stdexcept>
#include <string>

#include "hedge/render/render.h"

namespace hedge::cli {

struct FigureArguments {
  RenderOptions options;
  std::string title;
  CLI::Option* title_option = nullptr;
  bool no_hyperbola = false;
  bool no_reach_circles = false;
  std::string routes = "auto";  // --routes (render)
  std::string layout = "auto";  // --layout (render)

  // Figure kinds: a plan or sweep map (render, sweep) takes the drawing options; the others
  // (plots, schedule figures) take the size and title only.
  enum class Kind { kMap, kPlot };

  void AddTo(CLI::App* command, Kind kind = Kind::kMap) {
    AddSizeAndTitle(command);
    if (kind == Kind::kPlot) return;
    command
        ->add_option("--min-probability", options.min_probability,
                     "hide branches, routes and labels less probable than this")
        ->capture_default_str();
    command
        ->add_option("--label-every", options.label_every,
                     "write Pj at every n-th waypoint of a branch (0: automatic)")
        ->capture_default_str();
    command->add_flag("--no-hyperbola", no_hyperbola,
                      "do not shade the no-failure preference regions (eq. 17)");
    command->add_flag("--no-reach-circles", no_reach_circles, "do not draw the reach circles");
  }
  // The plan figure's own: how routes are drawn and whether each robot gets its own map.
  void AddPlanOptions(CLI::App* command) {
    command
        ->add_option("--routes", routes,
                     "route arrows: each (one per robot, start and destination), "
                     "per-destination (one per robot and destination, summed) or auto "
                     "(per-destination past " +
                         std::to_string(RenderOptions::kMaxEachRouteArrows) + " arrows)")
        ->capture_default_str()
        ->check(CLI::IsMember({"auto", "each", "per-destination"}));
    command
        ->add_option("--min-route-probability", options.min_route_probability,
                     "per-destination arrows: leave out those completed less often than this")
        ->capture_default_str();
    command
        ->add_option("--layout", layout,
                     "single (one map), per-robot (one small map per robot) or auto (per-robot "
                     "from " +
                         std::to_string(RenderOptions::kPerRobotFrom) + " robots)")
        ->capture_default_str()
        ->check(CLI::IsMember({"auto", "single", "per-robot"}));
  }
  void AddSizeAndTitle(CLI::App* command) {
    command
        ->add_option("--width", options.width,
                     "image width in pixels (points for PDF), at least 480 x --font-scale")
        ->capture_default_str()
        ->check(CLI::Range(1, 20000));
    command
        ->add_option("--height", options.height,
                     "image height in pixels (points for PDF), at least 360 x --font-scale")
        ->capture_default_str()
        ->check(CLI::Range(1, 20000));
    command
        ->add_option("--font-scale", options.font_scale,
                     "multiply fonts, lines and margins (0.5 fits a 252 x 180 pt PDF column)")
        ->capture_default_str();
    title_option = command->add_option(
        "--title", title, "title (default: the scenario and what is drawn; \"\" for none)");
  }
  // The options given; `default_title` when no --title was (an empty --title: none).
  RenderOptions Options(std::optional<std::string> default_title = std::nullopt) const {
    RenderOptions out = options;
    out.title = std::move(default_title);
    if (title_option != nullptr && title_option->count() > 0) out.title = title;
    out.route_arrows = routes == "each"              ? RenderOptions::RouteArrows::kEach
                       : routes == "per-destination" ? RenderOptions::RouteArrows::kPerDestination
                                                     : RenderOptions::RouteArrows::kAuto;
    out.layout = layout == "single"      ? RenderOptions::PlanLayout::kSingle
                 : layout == "per-robot" ? RenderOptions::PlanLayout::kPerRobot
                                         : RenderOptions::PlanLayout::kAuto;
    out.show_hyperbola = !no_hyperbola;
    out.show_reach_circles = !no_reach_circles;
    return out;
  }
  // A usage error (exit 2) before anything is planned: prints the first bad option.
  bool Usable() const {
    std::string why;
    if (Options().IsValid(&why)) return true;
    fmt::print(stderr, "error: {}\n", why);
    return false;
  }
};

}  // namespace hedge::cli

// hedge view: one self-contained HTML page to browse a saved plan (docs/figures.md, "Viewer").
#include <fmt/format.h>

#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>

#include "cli_common.h"
#include "hedge/io/json.h"

namespace hedge::cli {

// The page template (src/render/viewer.html, compiled in by CMake: viewer_html.cc.in).
std::string_view ViewerTemplate();

namespace {

constexpr std::string_view kPlaceholder = "/*HEDGE_PLAN_JSON*/";

struct ViewArguments {
  std::string plan_file;
  std::string output;
};

// The plan as JSON that can sit inside <script>: every '<' (only ever inside strings) written
// as \u003c, so no name can close the script element.
// A geodetic plan is embedded in the plane it was planned in (metres east and north of the
// origin), since the page draws positions and reach discs as lengths; "plane" says so.
std::string EmbeddableJson(const Plan& plan) {
  nlohmann::json j;
  if (plan.scenario.frame.is_geodetic()) {
    Plan in_plane = plan;
    in_plane.scenario.frame = Frame{};
    j = ToJson(in_plane);
    const Eigen::Vector2d origin = plan.scenario.frame.origin;
    j["plane"] = fmt::format("metres east and north of ({:.7f}, {:.7f}), the scenario's origin",
                             origin.x(), origin.y());
  } else {
    j = ToJson(plan);
  }
  const std::string json = j.dump(-1, ' ', /*ensure_ascii=*/true);
  std::string out;
  out.reserve(json.size() + 64);
  for (char c : json) {
    if (c == '<') {
      out += "\\u003c";
    } else {
      out += c;
    }
  }
  return out;
}

std::string ViewerPage(const Plan& plan) {
  const std::string_view page = ViewerTemplate();
  const std::size_t at = page.find(kPlaceholder);
  if (at == std::string_view::npos) throw std::logic_error("viewer template has no placeholder");
  std::string out(page.substr(0, at));
  out += EmbeddableJson(plan);
  out += page.substr(at + kPlaceholder.size());
  return out;
}

int RunView(const ViewArguments& args) {
  Plan plan;
  try {
    plan = ReadPlanJsonFile(args.plan_file);
  } catch (const PlanFileError& e) {
    // A scenario is the likeliest wrong input: say what to do with it.
    const std::string extension = std::filesystem::path(args.plan_file).extension().string();
    if (extension == ".yaml" || extension == ".yml") {
      throw PlanFileError(fmt::format(
          "{} (is this a scenario file? hedge view reads a plan: hedge plan {} --json > plan.json)",
          e.what(), args.plan_file));
    }
    throw;
  }
  WriteFileAtomically(args.output, ViewerPage(plan));
  fmt::print("wrote {} ({}: expected reward {:.6f}, {} knowledge states)\n", args.output,
             plan.scenario.name, plan.evaluation.expected_reward, plan.tree.num_nodes());
  return kExitOk;
}

}  // namespace

Command AddViewCommand(CLI::App& app) {
  auto args = std::make_shared<ViewArguments>();
  CLI::App* view = app.add_subcommand(
      "view", "write one self-contained HTML page to browse a saved plan (map, belief tree, time)");
  view->add_option("plan", args->plan_file, "plan JSON written by hedge plan --json")->required();
  view->add_option("-o,--output", args->output, "page to write, e.g. plan.html")->required();
  return [view, args]() -> int {
    if (!*view) return -1;
    return Guarded(args->plan_file, [&] { return RunView(*args); });
  };
}

}  // namespace hedge::cli

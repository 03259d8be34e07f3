// hedge render: plan a scenario and draw the plan.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>

#include "cli_common.h"
#include "figure_arguments.h"
#include "hedge/planner.h"
#include "hedge/render/render.h"

namespace hedge::cli {
namespace {

struct RenderArguments {
  std::string file;
  std::string output;
  FigureArguments figure;
};

int RunRender(const RenderArguments& args) {
  // Fail on a bad extension before spending time planning.
  ImageFormatFromPath(args.output);
  const Scenario scenario = LoadScenarioFile(args.file);
  const Plan plan = Planner(args.figure.planner).Solve(scenario);
  RenderPlan(plan, args.figure.Options(), args.output);
  fmt::print("wrote {} ({}: expected reward {:.6f}, {} decision nodes)\n", args.output,
             scenario.name, plan.evaluation.expected_reward, plan.tree.num_decision_nodes());
  return kExitOk;
}

}  // namespace

Command AddRenderCommand(CLI::App& app) {
  auto args = std::make_shared<RenderArguments>();
  CLI::App* render = app.add_subcommand(
      "render", "plan a scenario and draw the plan (.svg, .png or .pdf, from the extension)");
  render->add_option("file", args->file, "scenario YAML file")->required();
  render->add_option("-o,--output", args->output, "image to write: plan.svg, plan.png or plan.pdf")
      ->required();
  args->figure.AddTo(render);
  return [render, args]() -> int {
    if (!*render) return -1;
    if (!args->figure.Usable()) return kExitUsage;
    return Guarded(args->file, [&] { return RunRender(*args); });
  };
}

}  // namespace hedge::cli

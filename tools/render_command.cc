// hedge render: plan a scenario and draw the plan.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>

#include "cli_common.h"
#include "hedge/io/names.h"
#include "figure_arguments.h"
#include "interrupt.h"
#include "planning.h"
#include "hedge/planner.h"
#include "hedge/render/render.h"

namespace hedge::cli {
namespace {

struct RenderArguments {
  std::string file;
  std::string plan_file;  // --plan: a saved `hedge plan --json`, drawn without planning
  std::string output;
  FigureArguments figure;
  Planner::Options planner;
};

int RunRender(const RenderArguments& args) {
  // Ctrl-C from the start: before the plan it cancels the plan's token at once.
  InterruptToken();
  // Fail on a bad extension before spending time planning.
  ImageFormatFromPath(args.output);
  // The figure needs the whole tree: the exact plan (a saved --plan for others).
  const Plan plan = args.plan_file.empty()
                        ? PlanExactly(LoadScenarioFile(args.file), args.planner, "")
                        : ReadPlanJsonFile(args.plan_file);
  ReportStop(plan);
  const Scenario& scenario = plan.scenario;
  RenderPlan(plan, args.figure.Options(), args.output);
  fmt::print("wrote {} ({}: expected reward {:.6f}, {})\n", args.output, scenario.name,
             plan.evaluation.expected_reward,
             Counted(plan.tree.num_decision_nodes(), "decision node"));
  return ExitStatus();
}

}  // namespace

Command AddRenderCommand(CLI::App& app) {
  auto args = std::make_shared<RenderArguments>();
  CLI::App* render = app.add_subcommand(
      "render", "plan a scenario and draw the plan (.svg, .png or .pdf, from the extension)");
  CLI::Option* file = render->add_option("file", args->file, "scenario YAML file");
  render
      ->add_option("--plan", args->plan_file,
                   "draw this saved plan (hedge plan --json) instead of planning")
      ->excludes(file);
  render->add_option("-o,--output", args->output, "image to write: plan.svg, plan.png or plan.pdf")
      ->required();
  args->figure.AddTo(render);
  args->figure.AddPlanOptions(render);
  AddPlanningOptions(render, args->planner,
                     "stop the plan's search after this many seconds and draw the best plan "
                     "found, with a line on stderr (exit 0; 0: no limit); refuse trees estimated "
                     "far past it");
  return [render, args]() -> int {
    if (!*render) return -1;
    if (!args->figure.Usable()) return kExitUsage;
    if (args->file.empty() == args->plan_file.empty()) return MissingScenario("render");
    return Guarded(args->plan_file.empty() ? args->file : args->plan_file,
                   [&] { return RunRender(*args); });
  };
}

}  // namespace hedge::cli

// hedge export: a saved plan as GeoJSON, a sampled trajectory or ROS paths (hedge/io/export.h).
#include <iostream>
#include <memory>
#include <string>

#include <fmt/format.h>

#include "cli_common.h"
#include "hedge/io/export.h"

namespace hedge::cli {
namespace {

struct ExportArguments {
  std::string plan_file;
  std::string format;
  std::string output;
  ExportOptions options;
};

int RunExport(const ExportArguments& args) {
  // Usage checks come before reading the plan, so that a wrong value is named first.
  const ExportFormat format = ParseExportFormat(args.format);
  std::string why;
  if (!args.options.IsValid(&why)) {
    // "rate = 0: ..." names the option as the command line spells it.
    std::string flag = why.substr(0, why.find(' '));
    for (char& c : flag) c = c == '_' ? '-' : c;
    if (flag == "ros-frame-id") flag = "frame-id";
    throw std::invalid_argument("--" + flag + why.substr(why.find(' ')));
  }
  const Plan plan = ReadPlanJsonFile(args.plan_file);
  const std::string text = ExportPlan(plan, format, args.options);
  if (args.output.empty()) {
    std::cout << text;
    FlushStandardOutput();
    return kExitOk;
  }
  WriteFileAtomically(args.output, text);
  fmt::print("wrote {} ({} of {}, {} frame)\n", args.output, ToString(format),
             plan.scenario.name.empty() ? "(unnamed)" : plan.scenario.name,
             ToString(plan.scenario.frame.type));
  return kExitOk;
}

}  // namespace

Command AddExportCommand(CLI::App& app) {
  auto args = std::make_shared<ExportArguments>();
  CLI::App* command = app.add_subcommand(
      "export", "write a saved plan as GeoJSON, a time-sampled trajectory (CSV) or ROS paths");
  command->add_option("plan", args->plan_file, "saved plan (hedge plan --json)")->required();
  command->add_option("--format", args->format, "geojson, trajectory or ros-path")->required();
  command->add_option("-o,--output", args->output, "file to write (default: standard output)");
  command
      ->add_option("--rate", args->options.rate,
                   "samples per unit time (Hz) of the trajectory and ROS paths")
      ->capture_default_str();
  command
      ->add_option("--min-probability", args->options.min_probability,
                   "trajectory: only the branches at least this likely")
      ->capture_default_str();
  command->add_option("--branch", args->options.branch,
                      "the branch (a leaf's node id in the plan JSON): for ros-path (default: the "
                      "most likely), or the trajectory's only branch");
  command->add_option("--frame-id", args->options.ros_frame_id, "ros-path: header.frame_id")
      ->capture_default_str();
  return [command, args]() -> int {
    if (!*command) return -1;
    return Guarded(args->plan_file, [&] { return RunExport(*args); });
  };
}

}  // namespace hedge::cli

// The hedge command line: parses arguments, calls the library, prints. No model logic here;
// each subcommand is in its own tools/*_command.cc.
#include <algorithm>
#include <string>
#include <string_view>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <glog/logging.h>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include "cli_common.h"
#include "hedge/io/names.h"
#include "hedge/version.h"

int main(int argc, char** argv) {
  namespace cli = hedge::cli;
  // Ceres logs through glog; its line-search warnings (a flat objective near convergence) are
  // not the user's concern, and stderr is for hedge's own messages.
  FLAGS_minloglevel = google::GLOG_ERROR;
  google::InitGoogleLogging(argv[0]);
#if defined(__GLIBC__)
  // The planner's inner loops allocate and free buffers of hundreds of kB (Ceres' L-BFGS
  // memory, per-scope vectors), which glibc hands back to the kernel and faults in again each
  // time: 3 robots x 40 checkpoints took 51,024 page faults, 2,390 with these. A command that
  // exits loses nothing by keeping freed memory (the library leaves the choice to its users).
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
#endif
  CLI::App app{
      "hedge: plans proactive hedging paths for robot teams that may fail and talk only "
      "at checkpoints"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "hedge " HEDGE_VERSION_STRING);
  const std::vector<cli::Command> commands = {
      cli::AddPlanCommand(app),   cli::AddSimulateCommand(app), cli::AddCompareCommand(app),
      cli::AddRenderCommand(app), cli::AddSweepCommand(app),    cli::AddScheduleCommand(app),
      cli::AddViewCommand(app),   cli::AddExportCommand(app),   cli::AddNextCommand(app),
  };
  // CLI11 takes an unknown first word for an extra argument and asks for a subcommand; say
  // what was typed and what was probably meant instead.
  if (argc > 1 && argv[1][0] != '-') {
    std::vector<std::string> names;
    for (const CLI::App* command : app.get_subcommands([](CLI::App*) { return true; })) {
      names.push_back(command->get_name());
    }
    const std::string typed = argv[1];
    if (std::find(names.begin(), names.end(), typed) == names.end()) {
      const std::vector<std::string_view> valid(names.begin(), names.end());
      const auto nearest = hedge::NearestName(typed, valid);
      fmt::print(stderr, "error: unknown command '{}'{}\nRun with --help for the commands ({}).\n",
                 typed, nearest ? fmt::format(" (did you mean '{}'?)", *nearest) : "",
                 fmt::join(names, ", "));
      return cli::kExitUsage;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return cli::kExitUsage;
  }
  // Exactly one subcommand was parsed; the others answer -1.
  for (const cli::Command& command : commands) {
    if (const int status = command(); status >= 0) return status;
  }
  return cli::kExitUsage;
}

// The hedge command line: parses arguments, calls the library, prints. No model logic here;
// each subcommand is in its own tools/*_command.cc.
#include <vector>

#include <CLI/CLI.hpp>
#include <glog/logging.h>

#include "cli_common.h"
#include "hedge/version.h"

int main(int argc, char** argv) {
  namespace cli = hedge::cli;
  // Ceres logs through glog; its line-search warnings (a flat objective near convergence) are
  // not the user's concern, and stderr is for hedge's own messages.
  FLAGS_minloglevel = google::GLOG_ERROR;
  google::InitGoogleLogging(argv[0]);
  CLI::App app{"hedge: plans proactive hedging paths for robot teams that may fail and talk only "
               "at checkpoints"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "hedge " HEDGE_VERSION_STRING);
  const std::vector<cli::Command> commands = {
      cli::AddPlanCommand(app),
      cli::AddSimulateCommand(app),
      cli::AddCompareCommand(app),
      cli::AddRenderCommand(app),
      cli::AddSweepCommand(app),
      cli::AddScheduleCommand(app),
  };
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

// `auvhunt`: the command-line entry point. Parses the subcommand and runs it.
#include <CLI/CLI.hpp>

#include "clients/cli/commands.h"
#include "learner/torch_handover.h"

int main(int argc, char** argv) {
  auvhunt::learner::SetHandoverArgs(argc, argv);
  if (!auvhunt::learner::TorchLinked() && auvhunt::learner::HandsOverAtOnce(argc, argv)) {
    auvhunt::learner::HandOverToTorch(std::string("auvhunt ") + argv[1]);
  }
  CLI::App app{"auvhunt: teams of AUVs hunting an evading target in a 3D underwater world"};
  app.set_version_flag("--version", "auvhunt " AUVHUNT_VERSION);
  app.require_subcommand(1);
  int exit_code = 0;
  auvhunt::cli::AddLayoutCommands(&app, &exit_code);
  auvhunt::cli::AddRunCommand(&app, &exit_code);
  auvhunt::cli::AddPlotCommand(&app, &exit_code);
  auvhunt::cli::AddViewCommand(&app, &exit_code);
  auvhunt::cli::AddTrainCommands(&app, &exit_code);
  auvhunt::cli::AddEvalCommand(&app, &exit_code);
  auvhunt::cli::AddCompareCommand(&app, &exit_code);
  auvhunt::cli::AddDemosCommand(&app, &exit_code);
  auvhunt::cli::AddRemoteLayoutCommand(&app, &exit_code);
  auvhunt::cli::AddPredictorsCommand(&app, &exit_code);
  auvhunt::cli::AddJobsCommand(&app, &exit_code);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  return exit_code;
}

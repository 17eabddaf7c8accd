// Subcommands of the `auvhunt` command-line client. Each Add* registers its
// subcommand on the app; the callback stores the exit code in *exit_code.
#ifndef AUVHUNT_CLIENTS_CLI_COMMANDS_H_
#define AUVHUNT_CLIENTS_CLI_COMMANDS_H_

#include <string>

namespace CLI {
class App;
}

namespace auvhunt::cli {

// `auvhunt validate FILE` and `auvhunt scenarios`.
void AddLayoutCommands(CLI::App* app, int* exit_code);
// What `auvhunt validate FILE` does (also `layout validate` without
// --server): its exit code, the summary printed unless `quiet`.
int ValidateLayoutFile(const std::string& file, bool quiet);
// `auvhunt run`: episodes of a policy, summary table or JSON lines.
void AddRunCommand(CLI::App* app, int* exit_code);
// `auvhunt plot`: trajectory views and training curves.
void AddPlotCommand(CLI::App* app, int* exit_code);
// `auvhunt predictors`: state predictors on recorded episodes.
void AddPredictorsCommand(CLI::App* app, int* exit_code);
// `auvhunt layout validate|show FILE [--server ADDR]` and `layout generate`.
void AddRemoteLayoutCommand(CLI::App* app, int* exit_code);
// `auvhunt layout generate`, registered on the `layout` subcommand.
void AddLayoutGenerateCommand(CLI::App* layout, int* exit_code);
// `auvhunt layout from-octomap MAP.bt --out FILE`, on the `layout` subcommand.
void AddLayoutFromOctomapCommand(CLI::App* layout, int* exit_code);
// `auvhunt demos`: demonstrations of the scripted or OMPL hunters.
void AddDemosCommand(CLI::App* app, int* exit_code);
// `auvhunt train`: SAC and MADDPG hunters.
void AddTrainCommands(CLI::App* app, int* exit_code);
// `auvhunt eval`: trained hunters under a protocol.
void AddEvalCommand(CLI::App* app, int* exit_code);
// `auvhunt compare`: methods × scenarios under one protocol, tables and plots.
void AddCompareCommand(CLI::App* app, int* exit_code);
// `auvhunt jobs`: runs and evaluations on an auvhunt-learner service.
void AddJobsCommand(CLI::App* app, int* exit_code);
// `auvhunt view`: a self-contained HTML page replaying trajectories in 3D.
void AddViewCommand(CLI::App* app, int* exit_code);

}  // namespace auvhunt::cli

#endif  // AUVHUNT_CLIENTS_CLI_COMMANDS_H_

// The episode flags every command shares (--delay, --reward, the
// observation variants, ...), registered on a CLI11 command and applied to a
// sim::EpisodeConfig. Torch-free and world-free: the learner service parses a
// request's train flags through it in-process.
#ifndef AUVHUNT_CLIENTS_CLI_EPISODE_FLAGS_H_
#define AUVHUNT_CLIENTS_CLI_EPISODE_FLAGS_H_

#include <string>
#include <vector>

#include "absl/status/status.h"
#include "sim/env_config.h"

namespace CLI {
class App;
class Option;
}  // namespace CLI

namespace auvhunt::cli {

// The episode flags every command shares: --delay, --update-period,
// --delay-warmup, --loss, --extra-latency, --reward, --team-potential,
// --relative-bearing. A flag
// changes the episode configuration only when the user passed it, so what a
// command starts from (its defaults, or a checkpoint's configuration) holds
// otherwise.
class EpisodeFlags {
 public:
  // Registers the flags on `command`, their help naming `defaults`'s values;
  // `reward_default_why` (why this command's default reward is the one it
  // is) ends --reward's help.
  void Register(CLI::App* command, const sim::EpisodeConfig& defaults,
                const std::string& reward_default_why = "");

  // Applies the flags the user passed to `episode`. With `adopted_from`
  // (a checkpoint's name), every passed flag that changes a value is noted
  // in `*overrides` ("--delay 4 (the checkpoint has 2)"). INVALID_ARGUMENT
  // naming the flag for a bad value.
  absl::Status Apply(sim::EpisodeConfig* episode, const std::string& adopted_from = "",
                     std::vector<std::string>* overrides = nullptr) const;

  // `message` (a sim::SpecDifference) with the flag that sets the episode
  // field it names added: "episode.evader_velocity is true there but false
  // here" + " (--evader-velocity)". Unchanged when it names no such field.
  static std::string WithFlag(const std::string& message);

 private:
  sim::EpisodeConfig values_;
  std::string warmup_ = "true";
  std::string reward_ = "paper";
  CLI::Option* delay_ = nullptr;
  CLI::Option* update_period_ = nullptr;
  CLI::Option* warmup_flag_ = nullptr;
  CLI::Option* loss_ = nullptr;
  CLI::Option* extra_latency_ = nullptr;
  CLI::Option* reward_flag_ = nullptr;
  CLI::Option* relative_bearing_ = nullptr;
  CLI::Option* team_potential_ = nullptr;
  CLI::Option* evader_velocity_ = nullptr;
  CLI::Option* ring_progress_ = nullptr;
  CLI::Option* ring_gaps_ = nullptr;
};

// Registers --backend (StackConfig::backend) on `command`, into `backend`.
void AddBackendFlag(CLI::App* command, std::string* backend);

}  // namespace auvhunt::cli

#endif  // AUVHUNT_CLIENTS_CLI_EPISODE_FLAGS_H_

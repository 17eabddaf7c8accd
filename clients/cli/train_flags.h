// The `auvhunt train` flags that describe a run (everything but where it is
// written and how the command runs), registered on a CLI11 command and
// resolved into one runs::RunSpec (docs/architecture.md#two-descriptions).
// Torch-free and world-free: `train` resolves its flags here, and the learner
// service resolves a request's flags here in-process.
#ifndef AUVHUNT_CLIENTS_CLI_TRAIN_FLAGS_H_
#define AUVHUNT_CLIENTS_CLI_TRAIN_FLAGS_H_

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "clients/cli/episode_flags.h"
#include "clients/cli/learning_flags.h"
#include "learner/train_presets.h"
#include "runs/run_spec.h"

namespace CLI {
class App;
class Option;
}  // namespace CLI

namespace auvhunt::cli {

// What the run flags hold; unset optionals are the preset's.
struct TrainFlagValues {
  std::string algo = "sac";
  std::string scenario = "training";
  std::string layouts;           // a folder of layouts instead of --scenario
  std::string backend = "auto";  // the worlds' back-end (StackConfig::backend)
  std::optional<int> episodes;
  std::string preset = "cpu-budget";   // mappo with --algo mappo when not given
  std::vector<std::string> leave_out;  // parts of the preset's recipe not applied
  EpisodeFlags episode;
  uint64_t seed = 1;
  std::optional<int> envs;
  std::string critic;  // empty = the preset's (paper; bootstrap: central)
  std::string networks = "shared";
  std::optional<int> hidden;
  std::optional<double> max_minutes;
  int eval_every = 100;
  int eval_episodes = 200;  // milestone evaluations, docs/model.md#evaluation-protocols
  std::optional<double> updates_per_step;
  std::string predictor = "hold";
  std::optional<double> lr;  // the preset's: 3e-4 (mappo: 5e-4)
  std::optional<int> batch_size;
  std::optional<int> warmup;
  std::optional<double> initial_alpha;  // SacConfig's: 1.0
  // MADDPG's exploration noise: the first σ, the last, and the transitions
  // it falls over; each applies only when given.
  std::optional<double> noise, noise_end;
  std::optional<int64_t> noise_decay;
  std::string guide = "none";     // jump-start guide: none | scripted
  int guide_steps = 200;          // its first handover step H
  std::string residual = "none";  // residual hunters' base: none | scripted | scripted-fit
  double residual_scale = 0.3;
  std::string dagger;  // DAgger's expert ("" = the preset's): none | a scripted variant
  std::string dagger_loss = "squared";       // DAgger's imitation loss: squared | likelihood
  std::string dagger_learner = "imitation";  // DAgger's learner: imitation | sac
  bool actor_input_norm = false;             // standardise the actors' input by the demos
  LearningFlags learning;
  // The on-policy learner (--algo mappo); unset = the preset's.
  std::string curriculum;  // "" = none | capture | a ladder file
  std::optional<int64_t> env_steps;
  std::optional<int> rollout_steps;
  std::optional<int> ppo_epochs;
  std::optional<int> minibatches;
  std::optional<double> clip;
  std::optional<double> entropy_coef;
  std::optional<int64_t> eval_every_steps;
  std::optional<int64_t> checkpoint_every_steps;
};

// The run flags of `train`.
class TrainFlags {
 public:
  // Registers every run flag on `train`, writing into values().
  void Register(CLI::App* train);

  // The run the flags describe: the preset, then the flags given, resolved
  // into one RunSpec (what `train --print-run-spec` prints). `remote`: the
  // episodes are stepped on world servers. Errors name flags.
  absl::StatusOr<runs::RunSpec> Resolve(bool remote) const;

  const TrainFlagValues& values() const { return values_; }

 private:
  TrainFlagValues values_;
  CLI::Option* preset_flag_ = nullptr;
};

// An error about a field of the learner's configuration or of a run spec
// ("num_envs: must be ...", "learner.sac.hidden: ...", "stack.guide: ..."),
// as one about the `train` flag that sets it ("--envs: must be ...",
// "--hidden: ...", "--guide: ..."): the one table from fields to flags. Any
// other error unchanged, or, with `dash_unknown`, named as the flag of the
// same name ("--" in front).
absl::Status AsTrainFlag(const absl::Status& status, bool dash_unknown = false);

// The run spec that `auvhunt train ARGS` describes (`args` without "train"
// and without the command's own flags: --out, --resume, --server, ...),
// parsed and resolved in-process. INVALID_ARGUMENT naming the flag, for a
// flag train does not have too.
absl::StatusOr<runs::RunSpec> RunSpecOfTrainArgs(const std::vector<std::string>& args, bool remote);

}  // namespace auvhunt::cli

#endif  // AUVHUNT_CLIENTS_CLI_TRAIN_FLAGS_H_

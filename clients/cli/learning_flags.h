// The `train` flags of the learning variants of
// docs/model.md#learning-from-the-scripted-hunters: the critic's LayerNorm and
// entropy options, and demonstrations (file, minibatch share, pretraining,
// Q-filtered cloning). Registered on `train`, applied to its TrainConfig.
#ifndef AUVHUNT_CLIENTS_CLI_LEARNING_FLAGS_H_
#define AUVHUNT_CLIENTS_CLI_LEARNING_FLAGS_H_

#include <string>

#include "absl/status/status.h"
#include "learner/train_config.h"
#include "sim/env_config.h"

namespace CLI {
class App;
class Option;
}  // namespace CLI

namespace auvhunt::cli {

class LearningFlags {
 public:
  void Register(CLI::App* command);

  // Applies the flags passed on top of the preset's values in `config`.
  // INVALID_ARGUMENT naming the flag for a bad value, or for a demo setting
  // without a demo file (`demos_recorded`: the run records its own).
  absl::Status ApplySac(learner::TrainConfig* config, bool demos_recorded = false) const;

  const std::string& demos_file() const { return demos_; }
  // The entropy flag passed (--target-entropy, --no-entropy-backup: SAC's
  // only), or "" when neither was.
  std::string EntropyFlagPassed() const;

 private:
  std::string demos_;
  double demo_fraction_ = 0.5;
  int pretrain_actor_steps_ = 0, pretrain_critic_steps_ = 0;
  double bc_weight_ = 0.0;
  int bc_anneal_episodes_ = 0;
  double target_entropy_ = 0.0;
  bool layer_norm_ = false, no_entropy_backup_ = false;
  CLI::Option* demo_fraction_flag_ = nullptr;
  CLI::Option* pretrain_actor_flag_ = nullptr;
  CLI::Option* pretrain_critic_flag_ = nullptr;
  CLI::Option* bc_weight_flag_ = nullptr;
  CLI::Option* bc_anneal_flag_ = nullptr;
  CLI::Option* target_entropy_flag_ = nullptr;
  CLI::Option* layer_norm_flag_ = nullptr;
  CLI::Option* no_entropy_backup_flag_ = nullptr;
};

}  // namespace auvhunt::cli

#endif  // AUVHUNT_CLIENTS_CLI_LEARNING_FLAGS_H_

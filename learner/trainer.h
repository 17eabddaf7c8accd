// Training SAC hunters on any BatchedEnv (in-process or remote): warm-up,
// updates per transition, periodic frozen evaluation, per-episode metrics,
// a progress line, and atomic, resumable checkpoints (learner/checkpoint.h,
// learner/train_log.h). Torch-free interface.
#ifndef AUVHUNT_LEARNER_TRAINER_H_
#define AUVHUNT_LEARNER_TRAINER_H_

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "learner/train_config.h"
#include "sim/batched_env.h"
#include "sim/env_config.h"
#include "sim/evaluation.h"

namespace auvhunt::learner {

struct TrainResult {
  int episodes = 0;       // finished training episodes (all sessions)
  int64_t env_steps = 0;  // transitions
  int64_t updates = 0;
  int first_success_episode = -1;              // index of the first capture, −1 if none
  sim::Proportion success;                     // over the episodes of this call
  double wall_s = 0.0;                         // this call
  double total_wall_s = 0.0;                   // all sessions
  bool finished = false;                       // reached `episodes` (not stopped early)
  bool stop_requested = false;                 // stopped by config.stop_requested
  int guide_handover = -1;                     // the jump-start's H at the end (−1: no guide)
  std::vector<sim::EpisodeSummary> summaries;  // the episodes of this call, in end order
};

// Trains on `env`; `eval_env` (may be null) runs the frozen evaluations with
// deterministic actions. With resume, `env` should have been created with
// seed + CheckpointNextEpisode(out_dir) (learner/checkpoint.h) so episode
// seeds continue; a checkpoint of another setup is INVALID_ARGUMENT naming
// the first differing field.
absl::StatusOr<TrainResult> Train(sim::BatchedEnv* env, sim::BatchedEnv* eval_env,
                                  const TrainConfig& config);

// Trains the on-policy learner (algorithm "mappo", learner/mappo_agent.h) on
// `env` for config.mappo.env_steps env-steps, in rollouts of
// config.mappo.rollout_steps steps of every env, with the curriculum when
// config.curriculum is set (it needs an env that takes a DifficultyChooser).
// Milestones, metrics.csv, eval.csv, best/, checkpoints and exported actors
// as Train's. A resume restarts the episodes in progress at the checkpoint
// (rollouts end on a checkpoint), so with one env and rollout_steps a
// multiple of max_steps it continues exactly.
absl::StatusOr<TrainResult> TrainOnPolicy(sim::BatchedEnv* env, sim::BatchedEnv* eval_env,
                                          const TrainConfig& config);

// Fine-tuning (the paper's test protocol, docs/model.md#evaluation-protocols):
// loads the checkpoint, keeps training with stochastic actions on `env` for
// `episodes` episodes and returns the success over all of them, starting from
// an empty replay and without demonstrations or guide. A checkpoint trained by
// DAgger keeps its learning rule: config.dagger.expert (the checkpoint's
// expert, by name) labels the test episodes and the actors keep imitating,
// since its critics were never trained; without the expert it is
// INVALID_ARGUMENT naming it.
absl::StatusOr<TrainResult> Finetune(sim::BatchedEnv* env, const std::string& checkpoint,
                                     int episodes, const TrainConfig& config);

// Fine-tuning of an on-policy (mappo) checkpoint, which Finetune hands to:
// PPO keeps learning on `env`'s full task (no curriculum) from the
// checkpoint's actor, value network and optimiser until `episodes` episodes
// have ended; the first `episodes` of them are returned. Writes
// config.out_dir/finetune.csv and the team it ends with, config.out_dir/actors.
absl::StatusOr<TrainResult> FinetuneOnPolicy(sim::BatchedEnv* env, const std::string& checkpoint,
                                             int episodes, const TrainConfig& config);

}  // namespace auvhunt::learner

#endif  // AUVHUNT_LEARNER_TRAINER_H_

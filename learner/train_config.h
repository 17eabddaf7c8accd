// What a training run is: the algorithm, its learner's settings, the
// episodes' configuration and what helps the learner (guide, demos, DAgger,
// residual, curriculum). Plain data, torch-free; Validate() checks the rules
// between its parts (learner/train_presets.cc).
#ifndef AUVHUNT_LEARNER_TRAIN_CONFIG_H_
#define AUVHUNT_LEARNER_TRAIN_CONFIG_H_

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "absl/status/status.h"
#include "geometry/layout.h"
#include "learner/algorithm.h"
#include "learner/curriculum.h"
#include "learner/dagger.h"
#include "learner/group_predictor.h"
#include "learner/jump_start.h"
#include "learner/maddpg_config.h"
#include "learner/mappo_config.h"
#include "learner/minibatch.h"
#include "learner/sac_config.h"
#include "sim/env_config.h"
#include "sim/policy.h"

namespace auvhunt::learner {

class Collective;  // learner/collective.h

// The least standard deviation actor_input_norm divides by (the observation's
// numbers lie in [−2, 2]): a number the demos hold constant is amplified at
// most 20 times.
inline constexpr float kMinInputStd = 0.05f;

struct TrainConfig {
  Algorithm algorithm = Algorithm::kSac;  // recorded in checkpoints by its name
  std::string scenario;                   // recorded in checkpoints
  std::string predictor = "hold";  // recorded in checkpoints: the observation's predictor slot
  std::string preset;              // recorded in checkpoints: its name and parts left out
  int episodes = 1500;             // training episodes to finish
  int warmup_steps = 5000;         // transitions with random actions before updates
  double updates_per_step = 0.25;  // gradient updates per transition
  int replay_capacity = 300000;    // transitions
  int eval_every = 100;            // episodes between evaluations (0 = never)
  int eval_episodes = 20;          // frozen episodes per evaluation
  int checkpoint_every = 100;      // episodes between checkpoints (0 = only at the end)
  int keep_checkpoints = 2;        // older checkpoints are deleted
  uint64_t seed = 1;               // networks, sampling, warm-up actions
  // The training episodes' base seed (recorded in checkpoints, so a resume
  // keeps it): TrainingEpisodeSeed(seed) for new runs.
  uint64_t episode_seed_base = 0;
  bool progress = true;     // a progress line on stderr every few seconds
  double max_wall_s = 0.0;  // stop (with a checkpoint) after this long; 0 = no limit
  // Polled after every batch step: true = checkpoint and stop, as max_wall_s
  // does (a SIGTERM to `auvhunt train`, StopRun of the learner service).
  // Null = never.
  std::function<bool()> stop_requested;
  std::string out_dir;  // run folder: metrics.csv, eval.csv, checkpoints/, best/
  // The data-parallel ranks this process is one of (docs/distributed.md;
  // on-policy only; it must outlive the run). Null: this process alone.
  Collective* collective = nullptr;
  // With ranks: the session's first global episode, which the ranks' envs
  // were seeded from (docs/distributed.md#episode-seeds); −1: the
  // checkpoint's next episode.
  int64_t first_episode = -1;
  bool resume = false;  // continue from out_dir's latest checkpoint
  // The networks: SAC's settings, and MADDPG's sizes, learning rates, γ, τ,
  // batch, layout and critic input (algorithm "maddpg").
  SacConfig sac;
  MaddpgConfig maddpg;         // what MADDPG adds (algorithm "maddpg" only)
  sim::EpisodeConfig episode;  // recorded in checkpoints (delay, reward preset)
  // The learned predictor (ssig, mlp) the env's predictor slot uses, if any:
  // saved in every checkpoint and restored on resume.
  std::shared_ptr<GroupPredictor> group_predictor;
  // Jump-start: a guide acts for the first steps of each training episode
  // (learner/jump_start.h); none by default. Fine-tuning never uses it.
  JumpStartConfig jump_start;
  // Demonstrations: minibatch share, pretraining, Q-filtered cloning
  // (learner/minibatch.h); none by default. Fine-tuning never uses them.
  DemoConfig demos;
  // DAgger with a scripted expert; none by default. Not with a guide or a
  // residual.
  DaggerConfig dagger;
  // Standardise the actors' input by the demos' moments before pretraining:
  // (x − mean) / max(std, kMinInputStd) per observation number
  // (SacAgent::SetActorInput; needs demos). The observation's distances are
  // scaled by the volume (a 10 m slot error is 0.04 of a 500 m box), which
  // a cloning MLP resolves slowly.
  bool actor_input_norm = false;
  // Residual actors (sim::ResidualEnv wraps the env given to Train): the base's
  // name and the scale, recorded in checkpoints and exported actors.
  std::string residual_base;
  double residual_scale = 0.3;
  // The on-policy learner's settings (algorithm "mappo", TrainOnPolicy).
  MappoConfig mappo;
  // The capture curriculum (learner/curriculum.h); null = the scenario's
  // rule from the start. Training only.
  std::shared_ptr<const CurriculumConfig> curriculum;
  // The scenario's capture rule: what a level leaves unset (the curriculum's
  // numbers in the value input).
  geometry::CaptureSpec capture;
  // The run's description (a runs::RunSpec as JSON, written by `train`):
  // every checkpoint's state.json holds it as "run_spec" ("" = none).
  std::string run_spec_json;
  absl::Status Validate() const;
};

}  // namespace auvhunt::learner

#endif  // AUVHUNT_LEARNER_TRAIN_CONFIG_H_

// RunSpec: everything a training run is, as one plain value beside the
// environment's sim::EnvSpec: the layouts and back-end, the training
// episodes' configuration, the stack between the world and the learner
// (predictor slot, residual base, jump-start guide, DAgger expert,
// demonstrations) and the learner with its whole configuration. One JSON
// mapping (format "auvhunt.run_spec.v1", exact doubles), one Validate()
// whose errors name the dotted field, and a difference for resume checks.
// It holds names (a scenario, a demo file, a ladder inline), never
// processes, models or server addresses: where the run's files go and which
// world servers step it are the command's business, not the run's.
// docs/architecture.md#two-descriptions.
#ifndef AUVHUNT_RUNS_RUN_SPEC_H_
#define AUVHUNT_RUNS_RUN_SPEC_H_

#include <cstdint>
#include <optional>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "learner/algorithm.h"
#include "learner/curriculum.h"
#include "learner/maddpg_config.h"
#include "learner/mappo_config.h"
#include "learner/minibatch.h"
#include "learner/sac_config.h"
#include "learner/train_config.h"
#include "sim/env_config.h"

namespace auvhunt::runs {

inline constexpr char kRunSpecFormat[] = "auvhunt.run_spec.v1";

// What stands between the world and the learner.
struct StackSpec {
  // The observation's predictor slot: hold | dead_reckoning | kalman | mlp |
  // ssig | oracle (learner/predicting_env.h).
  std::string predictor = "hold";
  // Residual hunters: the scripted variant acting on the world's view ("" =
  // none) and the residual's scale, in (0, 1].
  std::string residual_base;
  double residual_scale = 0.3;
  // Jump-start: the scripted guide ("" = none), its first handover step and
  // how it falls (learner/jump_start.h).
  std::string guide;
  int guide_steps = 200;
  int guide_drop = 20;
  int guide_window = 100;
  double guide_drop_success = 0.6;
  // DAgger: the scripted expert ("" = none), its loss (squared error, or
  // likelihood) and learner (imitation only, or SAC with the labels as the
  // cloning target).
  std::string dagger_expert;
  bool dagger_squared_error = true;
  bool dagger_sac = false;
  // Demonstrations: the demo file's name ("" = none), the minibatch share,
  // pretraining and Q-filtered cloning (learner/minibatch.h).
  std::string demos;
  double demo_fraction = 0.5;
  int pretrain_actor_steps = 0;
  int pretrain_critic_steps = 0;
  double bc_weight = 0.0;
  int bc_anneal_episodes = 0;
  // Without a demo file: the scripted variant whose demonstrations the run
  // records into its folder first ("teacher.demos", kept for a resume;
  // "" = none), and how many episodes.
  std::string record_demos_with;
  int record_demos_episodes = 200;
  // Standardise the actors' input by the demos' moments.
  bool actor_input_norm = false;
};

// The learner and its whole configuration. The sections a learner does not
// read are neither written nor read (sac for SAC and MADDPG, maddpg for
// MADDPG, mappo for MAPPO).
struct LearnerSpec {
  learner::Algorithm algorithm = learner::Algorithm::kSac;
  std::string preset;  // the preset's label (its name and the parts left out)
  uint64_t seed = 1;   // networks, sampling and the training episodes' seeds
  // Off-policy runs are sized in episodes, MAPPO in mappo.env_steps.
  int episodes = 1500;
  int warmup_steps = 5000;
  double updates_per_step = 0.25;
  int replay_capacity = 300000;
  int eval_every = 100;  // episodes between milestone evaluations (0 = never)
  int eval_episodes = 20;
  int checkpoint_every = 100;
  int keep_checkpoints = 2;
  double max_wall_s = 0.0;  // stop with a checkpoint after this long (0 = no limit)
  learner::SacConfig sac;
  learner::MaddpgConfig maddpg;
  learner::MappoConfig mappo;
};

struct RunSpec {
  // A scenario name or layout file, or a set (gen:SEED:COUNT or a folder of
  // layouts; geometry::LoadLayoutSet).
  std::string scenario = "training";
  // The worlds' back-end: auto | exact | octree | bullet.
  std::string backend = "auto";
  int num_envs = 8;  // episodes stepped together
  // The training episodes as they run (start jitter, the algorithm's delay).
  sim::EpisodeConfig episode;
  StackSpec stack;
  LearnerSpec learner;
  // The capture curriculum, inline; none = the scenario's rule throughout.
  std::optional<learner::CurriculumConfig> curriculum;

  // OK when every number is in range and the parts agree (one of guide,
  // DAgger and residual; demos where the stack needs them); otherwise
  // INVALID_ARGUMENT naming the dotted field ("learner.sac.hidden: ...",
  // "stack.guide: ...").
  absl::Status Validate() const;
};

// Writes the learner's numbers and sections (algorithm, preset, seed, the
// sizes, the evaluation and checkpoint cadence, the wall-time cap, sac,
// maddpg, mappo) into `config`, leaving its other fields as they are.
void ApplyLearnerSpec(const LearnerSpec& learner, learner::TrainConfig* config);
// The learner's part of `config`: ApplyLearnerSpec's inverse.
LearnerSpec LearnerSpecOf(const learner::TrainConfig& config);
// The stack's demonstration settings (share, pretraining, cloning weight) as
// the trainer takes them; the demo file's rows are loaded by the command.
learner::DemoConfig DemoSettingsOf(const StackSpec& stack);

// The spec as one JSON object (pretty-printed, keys in a fixed order);
// doubles round-trip exactly.
std::string RunSpecToJson(const RunSpec& spec);

// Parses a JSON run spec: every key may be left out (RunSpec's defaults);
// an unknown key or a value of the wrong type is INVALID_ARGUMENT naming the
// dotted field. Does not Validate().
absl::StatusOr<RunSpec> RunSpecFromJson(const std::string& json);

// The first field, dotted, where the two specs differ, with both values
// ("learner.sac.hidden is 256 there but 128 here"), or "" when they agree on
// every field outside `ignored` (dotted prefixes, e.g. "learner.max_wall_s").
std::string RunSpecDifference(const RunSpec& there, const RunSpec& here,
                              const std::vector<std::string>& ignored = {});

}  // namespace auvhunt::runs

#endif  // AUVHUNT_RUNS_RUN_SPEC_H_

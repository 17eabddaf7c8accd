// Training presets, the rules that come with each algorithm's name and the
// trainer configuration's validation (TrainConfig::Validate), in one place
// (docs/learner.md).
#ifndef AUVHUNT_LEARNER_TRAIN_PRESETS_H_
#define AUVHUNT_LEARNER_TRAIN_PRESETS_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "learner/algorithm.h"
#include "learner/trainer.h"
#include "sim/env_config.h"

namespace auvhunt::learner {

// Applies preset `name` to `config` and `*num_envs`:
//   cpu-budget  sized by measurement for <= 75 min on 2 cores (BENCHMARKS.md):
//               1500 episodes, 8 envs, warm-up 10 000, 0.5 updates per
//               transition, replay 300 000, hidden 128, batch 256, and a 75 min
//               wall-time limit unless config->max_wall_s is set;
//   paper       Table 1 of the paper: 6000 episodes, one env, an update per
//               transition, replay 2048, hidden 256, batch 256, warm-up 1000;
//   bootstrap   cpu-budget's sizes with the fixes and the demonstration
//               settings of docs/model.md#learning-from-the-scripted-hunters
//               (docs/learner.md lists them):
//               1000 episodes, no warm-up, central critic with LayerNorm,
//               entropy target −1.5 without the entropy backup, initial α
//               0.01, demo share 0.5, 5000 cloning and 2000 critic steps,
//               Q-filtered cloning λ = 5 annealed over 500 episodes, and a
//               150 min limit unless config->max_wall_s is set. Its reward is
//               PresetReward's;
//   bootstrap-dagger  bootstrap's, frozen after the measurements of
//               RESULTS.md as the recipe whose teams capture: 4000 episodes,
//               hidden 256, demo share 0.25, 5000 cloning and no critic steps, a
//               45 min limit unless config->max_wall_s is set; with
//               PresetRecipe's parts (DAgger on scripted-v2, the observation
//               variants, the input standardisation).
//   teacher     the recipe whose teams capture (RESULTS.md, DAgger on
//               scripted-v2): cpu-budget's sizes with 4000 episodes, hidden
//               256, demo share 0.25 and 5000 cloning steps, a 45 min limit
//               unless --max-minutes says otherwise, reward team; with
//               PresetRecipe's parts (DAgger on scripted-v2, 200 demo
//               episodes of it recorded into the run folder unless --demos
//               names a file, --relative-bearing, --evader-velocity, the input
//               standardisation);
//   mappo       the on-policy learner from scratch (--algo mappo): 64 envs,
//               rollouts of 128 steps, 20 M env-steps, 120 min, reward team
//               with the team potential (docs/learner.md#mappo).
// INVALID_ARGUMENT ("preset: ...") for another name.
absl::Status ApplyTrainPreset(const std::string& name, TrainConfig* config, int* num_envs);

// The reward preset a training preset trains with unless --reward says
// otherwise: team for bootstrap, bootstrap-dagger, teacher and mappo, shaped
// for the others.
sim::RewardPreset PresetReward(const std::string& name);

// What a preset fixes beyond TrainConfig's sizes, after its parts left out.
struct PresetRecipe {
  std::string dagger_expert = "none";  // the DAgger teacher; "none" = no DAgger
  bool actor_input_norm = false;       // standardise the actors' input by the demos
  // A demo file is optional, required (its cloning and demo share), refused
  // (--leave-out demos), or recorded by the run itself from the DAgger
  // teacher when none is given (teacher).
  enum class Demos { kOptional, kRequired, kRefused, kRecorded } demos = Demos::kOptional;
};

// The parts of bootstrap-dagger that ApplyPresetRecipe can leave out, one
// training run each in the leave-one-out ablation (docs/learner.md):
//   dagger            the teacher's labels (SAC learns from the demos instead)
//   demos             the demo file: no cloning, demo share or standardisation
//   evader-velocity   the observation variant --evader-velocity
//   relative-bearing  the observation variant --relative-bearing
//   input-norm        the actors' input standardisation
std::vector<std::string> PresetParts(const std::string& name);

// Applies what preset `name` fixes beyond ApplyTrainPreset to `episode` (its
// observation variants) and returns the rest, without the parts named in
// `leave_out`. Presets without parts leave `episode` as it is and return
// PresetRecipe's defaults. INVALID_ARGUMENT ("leave-out: ...") for a part the
// preset does not have (or any part of a preset without parts) or one named
// twice.
absl::StatusOr<PresetRecipe> ApplyPresetRecipe(const std::string& name,
                                               const std::vector<std::string>& leave_out,
                                               sim::EpisodeConfig* episode);

// How a run names its preset in state.json: "bootstrap-dagger" or, with parts
// left out, "bootstrap-dagger -dagger -demos".
std::string PresetLabel(const std::string& name, const std::vector<std::string>& leave_out);

// The predictor slot `algorithm` trains with when `requested` is asked for:
// s4ac is SAC with the ssig predictor (`requested` must be hold or ssig);
// the others use `requested`. INVALID_ARGUMENT naming predictor otherwise.
absl::StatusOr<std::string> AlgorithmPredictor(Algorithm algorithm, const std::string& requested);

// What `algorithm` changes in a preset's learner before the flags apply:
// maddpg trains with MADDPG's joint critic where the preset has the paper's
// (its sizes and learning rates are the preset's, the paper's Table 1
// values by default); the SAC family keeps the preset's.
void ApplyAlgorithmLearner(Algorithm algorithm, TrainConfig* config);

// The episodes `algorithm` trains in: sac-oracle sees its collaborators
// without delay (L = 0, P_c = 1, a lossless channel); the others as given.
void ApplyAlgorithm(Algorithm algorithm, sim::EpisodeConfig* episode);

// The base episode seed of a training run with `seed`: its episodes use
// 10^9 · (seed + 1) + e, a range of its own for e < 10^9, disjoint from frozen
// evaluation and milestones (sim::kFrozenSeed + e, 1 000 000 + e) and demos
// (2 000 000 + e), and from every other training seed's. Runs recorded
// before this rule used seed · 1 000 003 (which for seeds 1 and 2 trained on
// evaluation and demo episodes); CheckpointEpisodeSeedBase keeps theirs.
// The largest seed a training run takes (TrainConfig::Validate): its
// episodes' seeds stay below 2^63.
inline constexpr uint64_t kMaxTrainingSeed = 1000000000ULL;
inline uint64_t TrainingEpisodeSeed(uint64_t seed) { return (seed + 1) * 1000000000ULL; }

}  // namespace auvhunt::learner

#endif  // AUVHUNT_LEARNER_TRAIN_PRESETS_H_

// Training checkpoints (docs/learner.md): a run folder holds
// checkpoints/ckpt-NNNNNN/ (networks, optimisers, replay, learned predictor,
// exported actors, state.json) and a `latest` pointer. Every checkpoint is
// written into a .tmp folder and renamed, so a kill never leaves a partial
// one behind. state.json records the run description: the environment's
// spec (sim/env_spec_json.h), the learner's sizes and the counters.
#ifndef AUVHUNT_LEARNER_CHECKPOINT_H_
#define AUVHUNT_LEARNER_CHECKPOINT_H_

#include <cstdint>
#include <string>

#include "absl/status/statusor.h"
#include "learner/replay_buffer.h"
#include "learner/team_agent.h"
#include "learner/train_config.h"
#include "nlohmann/json.hpp"
#include "sim/env_config.h"

namespace auvhunt::learner {

// Everything besides networks and replay that a checkpoint restores.
struct CheckpointCounters {
  int episodes = 0;          // finished training episodes
  int64_t env_steps = 0;     // transitions
  int64_t next_episode = 0;  // oldest episode in progress (numbering for resumed envs)
  int first_success = -1;    // first capturing episode, −1 if none
  double updates_due = 0.0;  // fractional updates carried over
  double wall_s = 0.0;       // wall time of all sessions
  std::string rng;           // the sampling generator's state (std::mt19937_64 text)
  int guide_handover = -1;   // the jump-start's handover step H (−1: no guide)
  std::string guide_window;  // its outcomes since the last drop of H ("0110…")
  // The run's identity, kept across resumes: pruning removes only this run's
  // older checkpoints ("" for checkpoints from before it was recorded).
  std::string run_id;
  // The curriculum's state (CurriculumRun::SaveState) of an off-policy run;
  // "" without a curriculum. The on-policy learner keeps it with its agent.
  std::string curriculum;
};

// A fresh run's identity: 16 random hex digits.
std::string NewRunId();

// Writes checkpoint ckpt-<counters.episodes> of `config.out_dir`
// atomically, points `latest` at it and keeps the newest
// config.keep_checkpoints of this run (counters.run_id; checkpoints of
// another run are never removed). INTERNAL naming the path on failure.
absl::Status WriteCheckpoint(const TrainConfig& config, const sim::EnvSpec& spec,
                             const TeamAgent& agent, const ReplayBuffer& buffer,
                             const CheckpointCounters& counters);

// Writes the actors of the best milestone evaluation so far to folder
// `config.out_dir`/best atomically: actors.bin, actors.json and a state.json
// like a checkpoint's with "milestone_success" (its success rate, [0, 1]), so
// a run whose later milestones fall back still holds its best team (an
// actors folder: `eval --checkpoint RUN/best`). INTERNAL naming the path.
absl::Status WriteBestActors(const TrainConfig& config, const sim::EnvSpec& spec,
                             const TeamAgent& agent, const CheckpointCounters& counters,
                             double milestone_success);
// Writes `agent`'s actors to folder `config.out_dir`/`name` atomically, as
// WriteBestActors does, with `extra` merged into its state.json: the team a
// fine-tuning run ends with is `FINETUNE_DIR/actors`. INTERNAL naming the path.
absl::Status WriteActorsFolder(const TrainConfig& config, const sim::EnvSpec& spec,
                               const TeamAgent& agent, const CheckpointCounters& counters,
                               const std::string& name, const nlohmann::json& extra);
// The milestone success of `out_dir`/best, −1 when there is none.
double BestMilestoneSuccess(const std::string& out_dir);
// A curriculum run's best window: the level and the captures in its window
// of the actors in `out_dir`/best-level (−1 and 0 when there are none).
struct BestLevelWindow {
  int level = -1;
  int successes = 0;
};
BestLevelWindow ReadBestLevelWindow(const std::string& out_dir);

// Checks that checkpoint folder `checkpoint` was written by a run like
// (`config`, `spec`): INVALID_ARGUMENT naming the first differing field of
// the spec or of the learner's sizes. Layout fields (volume, step limit) and
// start jitter may differ (fine-tuning runs on other layouts). Checkpoints
// from before the spec was recorded are compared by their fields.
absl::Status CheckSameSetup(const std::string& checkpoint, const TrainConfig& config,
                            const sim::EnvSpec& spec);

// For resuming (not fine-tuning): INVALID_ARGUMENT naming --demos when the
// checkpoint was trained with demonstrations and `config` has none (or other
// ones: a different number of rows or view), so a resumed run does not
// silently drop its demo share, pretraining being done already.
absl::Status CheckSameDemos(const std::string& checkpoint, const TrainConfig& config);

// Reads the counters of checkpoint folder `checkpoint`. NOT_FOUND /
// INVALID_ARGUMENT naming the file.
absl::StatusOr<CheckpointCounters> ReadCounters(const std::string& checkpoint);

// The spec recorded in checkpoint folder `checkpoint` (NOT_FOUND for a
// checkpoint from before the spec was recorded).
absl::StatusOr<sim::EnvSpec> ReadCheckpointSpec(const std::string& checkpoint);

// The learner's configuration a checkpoint was trained with (algorithm,
// scenario, predictor, network sizes and layout, critic, batch size,
// updates per transition, replay capacity, the DAgger expert's name and
// loss), for continuing it elsewhere
// (fine-tuning); the rest keeps TrainConfig's defaults.
absl::StatusOr<TrainConfig> ReadTrainConfig(const std::string& checkpoint);

// The folder of the newest checkpoint of a run folder (or `path` itself when
// it is a checkpoint folder, i.e. holds state.json). NOT_FOUND
// when there is none.
absl::StatusOr<std::string> LatestCheckpoint(const std::string& path);

// The number of the oldest episode in progress at the checkpoint: a resumed
// env seeded with seed + this number runs the episodes in progress again
// from their start (with one env, a checkpoint falls between episodes and
// the resumed run continues exactly).
absl::StatusOr<int64_t> CheckpointNextEpisode(const std::string& run_dir);

// The base episode seed the run in `run_dir` trained with (its latest
// checkpoint's episode_seed_base), so a resume keeps its episodes' seeds; a
// checkpoint from before it was recorded used `seed` · 1 000 003.
// The run spec (JSON) the newest checkpoint of run folder `run_dir` holds,
// "" when it holds none (checkpoints written before run specs).
std::string CheckpointRunSpec(const std::string& run_dir);

absl::StatusOr<uint64_t> CheckpointEpisodeSeedBase(const std::string& run_dir, uint64_t seed);

}  // namespace auvhunt::learner

#endif  // AUVHUNT_LEARNER_CHECKPOINT_H_

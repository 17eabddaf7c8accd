// A training run's curriculum (docs/model.md#curriculum): where the run stands
// on its ladder and the level each episode in progress was started at, shared
// by the off-policy and the on-policy training loops. Torch-free.
#ifndef AUVHUNT_LEARNER_CURRICULUM_RUN_H_
#define AUVHUNT_LEARNER_CURRICULUM_RUN_H_

#include <cstdint>
#include <string>
#include <unordered_map>

#include "absl/status/status.h"
#include "learner/curriculum.h"
#include "sim/batched_env.h"

namespace auvhunt::learner {

// What an ended episode counts for.
struct CurriculumOutcome {
  int level = 0;          // the level it ran at
  bool task = false;      // that level is the scenario's own rule
  bool promoted = false;  // it promoted the run (the window was cleared)
};

// The curriculum of one training run.
class CurriculumRun {
 public:
  CurriculumRun(const CurriculumConfig& config, uint64_t seed) : curriculum_(config, seed) {}
  // Gives the attached env back its scenario's own rule.
  ~CurriculumRun();
  CurriculumRun(const CurriculumRun&) = delete;
  CurriculumRun& operator=(const CurriculumRun&) = delete;

  // Makes `env` start every episode (also in the same-step auto-reset) at
  // the level Curriculum::Choose picks, remembered by the episode's number,
  // until this object is destroyed (`env` must outlive it). UNIMPLEMENTED
  // (naming --curriculum) for an env without the hook.
  absl::Status Attach(sim::BatchedEnv* env);

  // Episode `env_episode` (BatchStep's numbering) ended; counts it at its
  // level and forgets it. Prints a line to stderr on a promotion.
  CurriculumOutcome Record(int64_t env_episode, bool captured, int finished_episodes,
                           int64_t env_steps);

  // Record in two halves, for ranks that pool their episodes
  // (docs/distributed.md): the level of this process's episode `env_episode`
  // (forgotten), then an outcome at a level, of any rank, counted.
  int TakeLevel(int64_t env_episode);
  CurriculumOutcome RecordAt(int level, bool captured, int finished_episodes, int64_t env_steps);

  // The level episode `env_episode` runs at (the current level if unknown).
  int LevelOf(int64_t env_episode) const;

  const Curriculum& curriculum() const { return curriculum_; }
  int level() const { return curriculum_.level(); }
  // The index of the ladder's last level.
  int task_level() const { return curriculum_.num_levels() - 1; }
  // " | level 2/5 (window 40/200)" for the progress line.
  std::string ProgressSuffix() const;

  // The ladder's state (Curriculum::SaveState / RestoreState).
  std::string SaveState() const { return curriculum_.SaveState(); }
  absl::Status RestoreState(const std::string& json) { return curriculum_.RestoreState(json); }

 private:
  Curriculum curriculum_;
  sim::BatchedEnv* attached_ = nullptr;
  std::unordered_map<int64_t, int> level_of_;  // running episodes' levels
};

// Restores `run` (null: the run has no curriculum) from `saved`, the state a
// checkpoint in folder `from` holds ("" when it was trained without one).
// INVALID_ARGUMENT naming `from` when one of the two has a curriculum and the
// other not, or the ladders differ.
absl::Status RestoreCurriculum(const std::string& from, const std::string& saved,
                               CurriculumRun* run);

}  // namespace auvhunt::learner

#endif  // AUVHUNT_LEARNER_CURRICULUM_RUN_H_

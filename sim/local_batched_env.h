// BatchedEnv over in-process episodes, stepped in parallel on a thread pool.
#ifndef AUVHUNT_SIM_LOCAL_BATCHED_ENV_H_
#define AUVHUNT_SIM_LOCAL_BATCHED_ENV_H_

#include <deque>
#include <memory>
#include <vector>

#include "absl/status/statusor.h"
#include "geometry/world.h"
#include "sim/batched_env.h"
#include "sim/episode.h"
#include "sim/thread_pool.h"

namespace auvhunt::sim {

// A finished episode's recorded trajectory and the world it ran in.
struct RecordedEpisode {
  EpisodeSummary summary;
  std::vector<TrajectoryFrame> frames;
  std::shared_ptr<const geometry::World> world;
};

class LocalBatchedEnv : public BatchedEnv {
 public:
  // INVALID_ARGUMENT naming the field for a bad config.
  static absl::StatusOr<std::unique_ptr<LocalBatchedEnv>> Create(
      std::shared_ptr<const geometry::World> world, const BatchConfig& config);
  // Episodes over a set of worlds: episode e runs in worlds[(e +
  // config.layout_offset) mod worlds.size()]. The worlds must share volume,
  // hunter count and max_steps (INVALID_ARGUMENT naming worlds[k] otherwise).
  static absl::StatusOr<std::unique_ptr<LocalBatchedEnv>> Create(
      std::vector<std::shared_ptr<const geometry::World>> worlds, const BatchConfig& config);

  const EnvSpec& spec() const override { return spec_; }
  int num_envs() const override { return static_cast<int>(episodes_.size()); }
  absl::Status Reset(BatchStep* out) override;
  absl::Status ResetEnvs(const std::vector<int>& envs, BatchStep* out) override;
  absl::Status Step(const std::vector<float>& actions, BatchStep* out) override;
  absl::Status SetDifficultyChooser(DifficultyChooser chooser) override;

  // Step without auto-reset: envs whose episode ends stay ended (their
  // observation is the final one) until ResetEnvsAs restarts them; stepping
  // a batch that holds an ended env is FAILED_PRECONDITION.
  absl::Status StepWithoutReset(const std::vector<float>& actions, BatchStep* out);

  // Restarts the chosen envs as the given episode numbers (seed + number),
  // for clients that number episodes across several batches. `numbers`
  // must have one entry per env, each in [0, kMaxEpisodeNumber].
  absl::Status ResetEnvsAs(const std::vector<int>& envs, const std::vector<int64_t>& numbers,
                           BatchStep* out);

  // The last finished episodes' trajectories, oldest first (at most
  // keep_trajectories).
  // An upper bound on the bytes recording holds: each env's running episode
  // and keep_trajectories finished ones, each at most max_steps + 1 frames;
  // 0 without recording.
  size_t recording_bytes_bound() const;
  const std::deque<RecordedEpisode>& recorded() const { return recorded_; }
  // The episode running in env k (read-only view, e.g. for planners).
  const Episode& episode(int k) const { return *episodes_[k]; }
  // The first world of the set (the only one without a set).
  const geometry::World& world() const { return *worlds_.front(); }
  int num_worlds() const { return static_cast<int>(worlds_.size()); }

 private:
  LocalBatchedEnv(std::vector<std::shared_ptr<const geometry::World>> worlds,
                  const BatchConfig& config);
  void PrepareOutput(BatchStep* out) const;
  // Numbers env `env`'s next episode `number` and chooses its difficulty
  // (serially, in number order); StartEpisode then starts it.
  void NumberEpisode(int env, int64_t number);
  void StartEpisode(int env, int64_t number);
  void WriteEnv(int env, BatchStep* out) const;
  absl::Status CheckEnvs(const std::vector<int>& envs) const;
  absl::Status StepImpl(const std::vector<float>& actions, bool auto_reset, BatchStep* out);

  std::vector<std::shared_ptr<const geometry::World>> worlds_;
  BatchConfig config_;
  EnvSpec spec_;
  std::vector<std::unique_ptr<Episode>> episodes_;
  std::vector<int64_t> episode_numbers_;
  DifficultyChooser difficulty_chooser_;  // null = the scenario's own
  std::vector<Difficulty> difficulties_;  // [env] of the episode it starts next
  std::vector<EpisodeStep> steps_;
  int64_t next_episode_ = 0;
  ThreadPool pool_;
  std::deque<RecordedEpisode> recorded_;
};

}  // namespace auvhunt::sim

#endif  // AUVHUNT_SIM_LOCAL_BATCHED_ENV_H_

#include "sim/batched_env.h"

#include "absl/strings/str_cat.h"

namespace auvhunt::sim {

absl::Status BatchConfig::Validate() const {
  if (num_envs < 1 || num_envs > 4096) {
    return absl::InvalidArgumentError("num_envs: must be in [1, 4096]");
  }
  if (num_threads < 0 || num_threads > 256) {
    return absl::InvalidArgumentError("num_threads: must be in [0, 256]");
  }
  if (keep_trajectories < 0 || keep_trajectories > 1000) {
    return absl::InvalidArgumentError("keep_trajectories: must be in [0, 1000]");
  }
  if (seed_stride < 1 || seed_stride > 1024) {
    return absl::InvalidArgumentError("seed_stride: must be in [1, 1024]");
  }
  if (layout_offset < 0 || layout_offset > kMaxEpisodeNumber) {
    return absl::InvalidArgumentError("layout_offset: must be in [0, 2^53]");
  }
  return episode.Validate();
}

absl::Status BatchedEnv::SetDifficultyChooser(DifficultyChooser /*chooser*/) {
  return absl::UnimplementedError(
      "--curriculum: this environment cannot vary its episodes' difficulty (the world "
      "service's wire does not carry it); train in-process, without --server");
}

}  // namespace auvhunt::sim

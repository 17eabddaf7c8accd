#include "learner/maddpg_config.h"

namespace auvhunt::learner {

absl::Status MaddpgConfig::Validate() const {
  if (!(noise_start >= 0 && noise_start <= 1)) {
    return absl::InvalidArgumentError("noise_start: σ must be in [0, 1]");
  }
  if (!(noise_end >= 0 && noise_end <= 1)) {
    return absl::InvalidArgumentError("noise_end: σ must be in [0, 1]");
  }
  if (noise_decay_transitions < 0) {
    return absl::InvalidArgumentError("noise_decay_transitions: must be >= 0");
  }
  if (!(grad_clip > 0)) return absl::InvalidArgumentError("grad_clip: must be > 0");
  if (!(action_l2 >= 0 && action_l2 < 1)) {
    return absl::InvalidArgumentError("action_l2: must be in [0, 1)");
  }
  return absl::OkStatus();
}

}  // namespace auvhunt::learner

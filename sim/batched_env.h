// The batched-environment interface
// (docs/simulation.md#batches-auto-reset-and-seeds) that learners, planners and
// the world service drive, in-process (LocalBatchedEnv) or over gRPC.
// Torch-free and gRPC-free.
#ifndef AUVHUNT_SIM_BATCHED_ENV_H_
#define AUVHUNT_SIM_BATCHED_ENV_H_

#include <cstdint>
#include <functional>
#include <vector>

#include "absl/status/status.h"
#include "sim/difficulty.h"
#include "sim/env_config.h"
#include "sim/outcome.h"

namespace auvhunt::sim {

// The largest episode number (and layout offset) a batch takes: 2^53, so
// that numbers, their sums and their JSON/double forms stay exact and never
// overflow however long a batch runs after it.
inline constexpr int64_t kMaxEpisodeNumber = int64_t{1} << 53;

// How a batch of episodes is made: its size, seeds and episode settings.
// Plain data with documented defaults; every implementation (in-process,
// remote) and the world service take it. Validate() before use.
struct BatchConfig {
  int num_envs = 1;   // N, in [1, 4096]
  uint64_t seed = 0;  // episode e uses seed + seed_stride·e
  // Episode e is the batch's global episode seed_stride·e (its seed above,
  // its layout below): data-parallel ranks r of W run seed = base + r and
  // stride W, so their episodes never share a seed. In [1, 1024].
  int seed_stride = 1;
  int num_threads = 0;        // pool workers besides the caller, [0, 256]; 0 = inline
  bool global_state = true;   // fill global_state / final_global_state
  int keep_trajectories = 0;  // recorded finished episodes kept, [0, 1000] (0 = none)
  // With a set of layouts, episode e runs on layout (seed_stride·e + layout_offset) mod
  // the set's size (a resumed run keeps its layouts' order), in
  // [0, kMaxEpisodeNumber].
  int64_t layout_offset = 0;
  EpisodeConfig episode;
  // INVALID_ARGUMENT naming the field when out of range (the episode's too).
  absl::Status Validate() const;
};

// Summary of an episode that ended during a step.
struct EpisodeSummary {
  int env = 0;          // env index in the batch
  int64_t episode = 0;  // episode number e (seed = base seed + e)
  uint64_t seed = 0;
  Outcome outcome = Outcome::kNone;
  int steps = 0;
  int first_detection_step = -1;      // −1 when no hunter came within 50 m
  double mean_return = 0.0;           // mean over hunters of the episode return
  double mean_reward_per_step = 0.0;  // mean over hunters of return / steps
};

// The arrays of one batched reset or step, all row-major float32 where
// numeric: N envs × H hunters × D observation numbers, etc.
struct BatchStep {
  std::vector<float> observation;         // [N][H][D]; first obs of the next episode after an end
  std::vector<float> reward;              // [N][H] (0 after a reset)
  std::vector<float> reward_terms;        // [N][H][kNumRewardTerms]
  std::vector<uint8_t> terminated;        // [N]
  std::vector<uint8_t> truncated;         // [N]
  std::vector<Outcome> outcome;           // [N], kNone while running
  std::vector<float> final_observation;   // [N][H][D], valid where an episode ended
  std::vector<float> global_state;        // [N][G] (when requested)
  std::vector<float> final_global_state;  // [N][G] (when requested), valid where ended
  std::vector<float> information_age;     // [N][H][H−1] steps, cyclic order of the observation
  std::vector<float> final_information_age;  // [N][H][H−1], valid where an episode ended
  std::vector<int64_t> episode;              // [N] number of the episode now running
  std::vector<EpisodeSummary> ended;         // episodes that ended in this step, by env index
};

// Chooses the difficulty of episode number `episode` as it starts (the
// capture curriculum). Returns a valid Difficulty.
using DifficultyChooser = std::function<Difficulty(int64_t episode)>;

class BatchedEnv {
 public:
  virtual ~BatchedEnv() = default;

  virtual const EnvSpec& spec() const = 0;
  virtual int num_envs() const = 0;

  // Starts fresh episodes in every env: env k runs episode k with seed
  // base_seed + k, and numbering restarts. Fills observation (and the rest
  // with zeros).
  virtual absl::Status Reset(BatchStep* out) = 0;

  // Restarts chosen envs with the next episode numbers (in the order given);
  // the other envs keep running and their observations are repeated.
  // INVALID_ARGUMENT for an index out of range or repeated.
  virtual absl::Status ResetEnvs(const std::vector<int>& envs, BatchStep* out) = 0;

  // Steps every env with actions [N][H][3]. An env whose episode ends is
  // reset in the same step (same-step auto-reset): its reward, flags and
  // outcome are of the ended episode, final_* hold its last observation and
  // state, observation is already the next episode's first. INVALID_ARGUMENT
  // (and no state change) for a wrong size or a NaN/Inf action.
  virtual absl::Status Step(const std::vector<float>& actions, BatchStep* out) = 0;

  // From now on calls `chooser` once as each episode starts (Reset,
  // ResetEnvs and the same-step auto-reset, in the order of their numbers,
  // on the calling thread) and runs that episode at the difficulty it
  // returns; null restores the scenario's own. UNIMPLEMENTED (naming
  // --curriculum) where the env cannot: a remote env, whose wire does not
  // carry a difficulty.
  virtual absl::Status SetDifficultyChooser(DifficultyChooser chooser);
};

}  // namespace auvhunt::sim

#endif  // AUVHUNT_SIM_BATCHED_ENV_H_

// Demonstrations (docs/model.md#learning-from-the-scripted-hunters): what a
// non-learned policy (the scripted or OMPL hunters) did, recorded from the
// world's view, episode by episode, so that `train` can render them through its
// own predictor slot. A file holds a JSON header (the env spec and how the file
// was made) and, per episode, its observations, global states and information
// ages at steps 0 … T, its T actions (clipped to ±(1 − 1e-3) so that log π(a)
// is finite under a tanh-Gaussian) and rewards, and how it ended: row t (as
// docs/learner.md lists it) is (o_t, a_t, r_t, o_{t+1}, g_t, g_{t+1}, ages_t),
// terminated/truncated on the last row. Torch-free.
#ifndef AUVHUNT_LEARNER_DEMO_FILE_H_
#define AUVHUNT_LEARNER_DEMO_FILE_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "sim/batched_env.h"
#include "sim/env_config.h"
#include "sim/policy.h"

namespace auvhunt::learner {

inline constexpr char kDemosFormat[] = "auvhunt.demos.v1";
inline constexpr uint64_t kDemoSeed = 2000000;  // demo episode e uses seed 2 000 000 + e
inline constexpr float kDemoActionLimit = 1.0f - 1e-3f;

// How a demo file was made.
struct DemoHeader {
  sim::EnvSpec spec;     // the world's spec (delay, channel, reward, variant)
  std::string policy;    // scripted | ompl
  std::string scenario;  // the layout's name
  uint64_t first_seed = kDemoSeed;
  std::string predictor_from;  // frozen learned predictor to render with ("" = none)
  std::string command;         // the command line that made the file
};

// One demonstrated episode from the world's view (steps T ≥ 1).
struct DemoEpisode {
  int64_t number = 0;                  // episode e (seed first_seed + e)
  std::vector<float> observation;      // [T + 1][H][D]; the last is the final observation
  std::vector<float> global_state;     // [T + 1][G]
  std::vector<float> information_age;  // [T + 1][H][H − 1]
  std::vector<float> action;           // [T][H][3], clipped to ±kDemoActionLimit
  std::vector<float> reward;           // [T][H]
  bool terminated = false;             // the last step ended it (not a timeout)
  bool truncated = false;              // it ran out of steps
  sim::Outcome outcome = sim::Outcome::kNone;
  int steps(int num_hunters) const {
    return static_cast<int>(reward.size() / static_cast<size_t>(num_hunters));
  }
};

struct DemoSet {
  DemoHeader header;
  std::vector<DemoEpisode> episodes;  // in episode order
  int64_t rows() const;               // transitions
  int successes() const;              // captured episodes
};

// Runs `policy` on `env` (which must report the global state and the
// information ages) until episodes 0 … count − 1 have ended and returns
// them in episode order; later episodes the auto-reset started are dropped.
absl::StatusOr<std::vector<DemoEpisode>> RecordDemos(sim::BatchedEnv* env, sim::Policy* policy,
                                                     int count);

// Writes `demos` to `path` (via path.tmp and a rename: all or nothing).
absl::Status WriteDemos(const std::string& path, const DemoSet& demos);

// Reads a demo file: NOT_FOUND for a missing file, INVALID_ARGUMENT naming
// the file for a FIFO or device (nothing read), another format, a corrupt
// header or a truncated body; RESOURCE_EXHAUSTED over 8 GB.
absl::StatusOr<DemoSet> ReadDemos(const std::string& path);

// OK when `demos` were recorded in episodes of `spec`; otherwise
// INVALID_ARGUMENT naming the first differing field ("demos: episode.delay.
// latency is 2 there but 0 here"). Start jitter is not compared.
absl::Status CheckDemosMatch(const DemoSet& demos, const sim::EnvSpec& spec);

}  // namespace auvhunt::learner

#endif  // AUVHUNT_LEARNER_DEMO_FILE_H_

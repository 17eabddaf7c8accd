// Replay buffer of batched transitions: per env step, every hunter's
// observation, action, reward and next observation, the episode-end flag,
// the global true state and the collaborators' information ages (for state
// predictors). Torch-free; fixed capacity ring.
#ifndef AUVHUNT_LEARNER_REPLAY_BUFFER_H_
#define AUVHUNT_LEARNER_REPLAY_BUFFER_H_

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "sim/batched_env.h"

namespace auvhunt::learner {

// A sampled minibatch, row-major: B transitions.
struct TransitionBatch {
  int size = 0;
  std::vector<float> obs;          // [B][H][D]
  std::vector<float> action;       // [B][H][3]
  std::vector<float> reward;       // [B][H]
  std::vector<float> next_obs;     // [B][H][D]
  std::vector<float> done;         // [B] 1 when the episode terminated (not truncated)
  std::vector<float> global;       // [B][G]
  std::vector<float> next_global;  // [B][G]
  // Filled by the trainer for a critic that reads the global state
  // (NeedsCentralState: CriticInput::kCentral, kGlobal):
  // every hunter's sim::ObservationCodec::CentralState of global and
  // next_global, [B][H][C]; empty otherwise.
  std::vector<float> central;
  std::vector<float> next_central;
  // [B] 1 for rows from demonstrations (the Q-filtered cloning term); empty
  // when there are none.
  std::vector<float> demo;
  // [B][H][3] an expert's action for every row (DAgger with SAC: the target
  // of the cloning term); empty when the buffer holds no labels.
  std::vector<float> label;
};

// Appends `more`'s rows to `batch` (same shapes), for minibatches drawn from
// two buffers.
void AppendBatch(const TransitionBatch& more, TransitionBatch* batch);

class ReplayBuffer {
 public:
  // `labelled`: every row also holds an expert's action (Add's `labels`).
  ReplayBuffer(int capacity, int num_hunters, int obs_dim, int global_dim, bool labelled = false);

  // Adds the N transitions from `before` through `actions` to `after` (the
  // output of the step). Ended envs take their next observation from
  // after.final_observation. A labelled buffer needs `labels` ([N][H][3]).
  void Add(const sim::BatchStep& before, const std::vector<float>& actions,
           const sim::BatchStep& after, const std::vector<float>* labels = nullptr);
  // Samples `batch` transitions uniformly with replacement.
  void Sample(int batch, std::mt19937_64* rng, TransitionBatch* out) const;

  int64_t size() const { return size_; }
  int capacity() const { return capacity_; }
  int64_t total_added() const { return added_; }
  int num_hunters() const { return h_; }
  int obs_dim() const { return d_; }
  int global_dim() const { return g_; }
  bool labelled() const { return labelled_; }

  // The mean and standard deviation of every observation number over the
  // held rows and hunters (`obs_dim()` each; empty when the buffer is).
  void ObservationMoments(std::vector<float>* mean, std::vector<float>* std) const;

  // Binary save/load (a header with the shapes and whether rows are labelled,
  // then the arrays).
  absl::Status Save(const std::string& path) const;
  absl::Status Load(const std::string& path);

 private:
  int capacity_, h_, d_, g_;
  bool labelled_;
  int64_t size_ = 0, next_ = 0, added_ = 0;
  std::vector<float> obs_, action_, reward_, next_obs_, done_, global_, next_global_, label_;
};

}  // namespace auvhunt::learner

#endif  // AUVHUNT_LEARNER_REPLAY_BUFFER_H_

// MAPPO for a team of hunters (docs/learner.md#mappo): one shared
// tanh-squashed Gaussian actor over every hunter's observation (a
// state-independent log σ) and one shared value network with LayerNorm over
// the centralised input (the hunter's rotated global state, its observation
// and the curriculum level's numbers), trained by PPO's clipped surrogate.
// The exported actors keep SacAgent's format (three means, three log σ), so
// eval, run, compare and the viewer read them unchanged. Torch-free
// interface; libtorch lives in mappo_agent.cc.
#ifndef AUVHUNT_LEARNER_MAPPO_AGENT_H_
#define AUVHUNT_LEARNER_MAPPO_AGENT_H_

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "learner/collective.h"
#include "learner/mappo_config.h"
#include "learner/team_agent.h"

namespace auvhunt::learner {

// A rollout's samples, one row per (step, env, hunter), S rows.
struct PpoBatch {
  int64_t size = 0;
  std::vector<float> obs;        // [S][D]
  std::vector<float> value_in;   // [S][V]
  std::vector<float> u;          // [S][3] the pre-tanh samples
  std::vector<float> log_prob;   // [S] log N(u; μ_old, σ_old)
  std::vector<float> advantage;  // [S] (normalised per minibatch in Learn)
  std::vector<float> ret;        // [S] value targets, unnormalised
  // Epoch e's order of the rows (a permutation of [0, S)); empty: a random
  // one from the agent's generator. For tests of data-parallel updates.
  std::vector<std::vector<int64_t>> orders;
};

// What one Learn call measured, averaged over its minibatches.
struct PpoStats {
  double policy_loss = 0.0, value_loss = 0.0, entropy = 0.0;
  double approx_kl = 0.0, clip_fraction = 0.0, grad_norm = 0.0;
  double log_std = 0.0;  // mean of the Gaussian's log σ after the update
};

class MappoAgent : public TeamAgent {
 public:
  // `value_dim` numbers per value input row. Every random number (initial
  // weights, samples, minibatch order) comes from a generator seeded with
  // `seed`.
  MappoAgent(int num_hunters, int obs_dim, int value_dim, const MappoConfig& config, uint64_t seed);
  ~MappoAgent() override;
  MappoAgent(const MappoAgent&) = delete;
  MappoAgent& operator=(const MappoAgent&) = delete;

  // Actions [N][H][3]: tanh of the mean when `deterministic`, of a sample
  // otherwise.
  void Act(const std::vector<float>& obs, int num_envs, bool deterministic,
           std::vector<float>* actions) override;
  // Samples for observations [N][H][D]: u [N][H][3], log N(u; μ, σ) [N][H]
  // and the actions tanh(u).
  void Sample(const std::vector<float>& obs, int num_envs, std::vector<float>* u,
              std::vector<float>* log_prob, std::vector<float>* actions);
  // The Gaussian's mean [R][3] and log σ [3] for observation rows [R][D].
  void Distribution(const std::vector<float>& obs, int rows, std::vector<float>* mean,
                    std::vector<float>* log_std);
  // V for value input rows [R][V], in return units (denormalised).
  void Values(const std::vector<float>& value_in, int rows, std::vector<float>* values);
  // Folds the rollout's targets into the value normalisation, then runs
  // config.epochs passes of config.minibatches minibatches. With a
  // distributed collective (docs/distributed.md) `batch` is this rank's
  // shard, the same size on every rank: the targets' moments and each
  // minibatch's advantage mean and deviation are all-reduced, and the
  // gradients averaged over the ranks before clipping and every step, so
  // the update is the one of the union of the ranks' minibatches. A failed
  // all-reduce is returned (naming the rank that stopped).
  absl::StatusOr<PpoStats> Learn(const PpoBatch& batch);
  // The ranks Learn averages over (null or alone: this process only); it
  // must outlive the agent.
  void set_collective(Collective* collective) { collective_ = collective; }
  // Gives every rank rank 0's networks, log σ and value normalisation (at
  // the start of a run and after a resume).
  absl::Status BroadcastParameters();
  // Compares the ranks' parameters (every rank's ParameterDigest). Ranks on
  // machines whose kernels round differently can drift apart; when they
  // have, every rank takes rank 0's parameters (BroadcastParameters).
  // Returns the digests in rank order when they differed, empty when every
  // rank held the same (or there are no ranks).
  absl::StatusOr<std::vector<uint64_t>> AlignParameters();
  // A 64-bit FNV-1a hash of the networks' and log σ's bytes: equal exactly
  // when the parameters are equal bit for bit.
  uint64_t ParameterDigest() const;
  // Reseeds the generator that samples actions and minibatch orders (ranks
  // sample differently from rank 0's restored generator).
  void ReseedSampling(uint64_t seed);
  // The losses Learn would start from on `batch` (one minibatch of it all,
  // advantages normalised), without a step, for tests.
  PpoStats Losses(const PpoBatch& batch);

  // Off-policy updates are not this learner's: they return 0 and change nothing.
  UpdateStats Update(const TransitionBatch&, const UpdateOptions&) override { return {}; }
  double PretrainActor(const TransitionBatch&) override { return 0.0; }
  double ImitationUpdate(const TransitionBatch&) override { return 0.0; }
  double LikelihoodUpdate(const TransitionBatch&) override { return 0.0; }

  // Networks, optimiser, value normalisation, generator and the trainer's
  // state (set_trainer_state) into / from folder `dir`.
  absl::Status Save(const std::string& dir) const override;
  absl::Status Load(const std::string& dir) override;
  // The on-policy trainer's own state (curriculum, counters), saved with the
  // networks so a checkpoint holds it atomically.
  void set_trainer_state(std::string state) { trainer_state_ = std::move(state); }
  const std::string& trainer_state() const { return trainer_state_; }

  void SetActorInput(const std::vector<float>& mean, const std::vector<float>& scale) override;
  // The actor in exported_actor.h's format: l3's log σ rows hold zero weights
  // and the state-independent log σ as bias.
  absl::Status ExportActors(const std::string& path) const override;
  int actor_outputs() const override { return 6; }
  double ParameterChecksum() const override;
  int64_t num_updates() const override;
  const MappoConfig& config() const { return config_; }

 private:
  struct Impl;
  MappoConfig config_;
  std::unique_ptr<Impl> impl_;
  Collective* collective_ = nullptr;
  std::string trainer_state_;
};

}  // namespace auvhunt::learner

#endif  // AUVHUNT_LEARNER_MAPPO_AGENT_H_

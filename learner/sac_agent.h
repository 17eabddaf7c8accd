// Soft Actor-Critic for a team of hunters: one tanh-squashed Gaussian actor
// and twin critics (with targets) per hunter, and a per-hunter entropy
// temperature. Torch-free interface; libtorch lives in sac_agent.cc.
#ifndef AUVHUNT_LEARNER_SAC_AGENT_H_
#define AUVHUNT_LEARNER_SAC_AGENT_H_

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "learner/replay_buffer.h"
#include "learner/sac_config.h"
#include "learner/team_agent.h"

namespace auvhunt::learner {

class SacAgent : public TeamAgent {
 public:
  // Draws every random number (initial weights, sampled actions) from a
  // generator of its own seeded with `seed`: agents of the same seed are
  // alike, whatever else uses torch's global generator.
  // `central_dim` sizes the global state of the critics that read it
  // (NeedsCentralState; sim::ObservationCodec::central_state_size()).
  SacAgent(int num_hunters, int obs_dim, const SacConfig& config, uint64_t seed,
           int central_dim = 0);
  ~SacAgent() override;
  SacAgent(const SacAgent&) = delete;
  SacAgent& operator=(const SacAgent&) = delete;

  // Actions [N][H][3] in (−1, 1) for observations [N][H][D]: tanh of the
  // mean when `deterministic`, a sample otherwise.
  void Act(const std::vector<float>& obs, int num_envs, bool deterministic,
           std::vector<float>* actions) override;

  // One gradient step of critics, actors and temperatures on `batch`, then
  // the Polyak update of the target critics; `options` adds the Q-filtered
  // cloning term or restricts the step to the critics.
  UpdateStats Update(const TransitionBatch& batch, const UpdateOptions& options = {}) override;

  // One behaviour-cloning step of the actors on `batch`: maximises
  // log π(a | o) of its actions
  // (docs/model.md#learning-from-the-scripted-hunters). Returns the negative
  // log-likelihood per hunter and row.
  double PretrainActor(const TransitionBatch& batch) override;
  // One DAgger step of the actors on expert-labelled rows (`batch`'s
  // actions): squared error of tanh(mean) to the label, plus the likelihood
  // of the label for the spread (the mean held fixed there). Counted in
  // num_updates(); returns the squared error per hunter and row.
  double ImitationUpdate(const TransitionBatch& batch) override;
  // PretrainActor counted as an update (DAgger with the likelihood loss);
  // returns the negative log-likelihood per hunter and row.
  double LikelihoodUpdate(const TransitionBatch& batch) override;

  // Networks, optimisers and the generator's state into / from folder `dir`
  // (torch_rng.pt holds the generator).
  absl::Status Save(const std::string& dir) const override;
  absl::Status Load(const std::string& dir) override;

  // Standardises the actors' input: observation number k becomes
  // (x_k − mean[k]) · scale[k] before their first layer (identity until
  // set). Saved and loaded with the networks (actor_input.pt); exported
  // actors have it folded into their first layer. Sizes must be the
  // observation's.
  void SetActorInput(const std::vector<float>& mean, const std::vector<float>& scale) override;

  // Writes the actors as plain float32 weights (actors.bin) that
  // ExportedActor loads without torch. Layout documented in exported_actor.h.
  absl::Status ExportActors(const std::string& path) const override;
  int actor_outputs() const override { return 6; }

  // A fingerprint of every parameter (sum of squares), for tests.
  double ParameterChecksum() const override;
  int64_t num_updates() const override;
  const SacConfig& config() const { return config_; }

 private:
  struct Impl;
  absl::Status LoadUnchecked(const std::string& dir);
  SacConfig config_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace auvhunt::learner

#endif  // AUVHUNT_LEARNER_SAC_AGENT_H_

// The learner a training run drives: one actor per hunter (or one shared),
// its critics and optimisers, whatever the algorithm (SacAgent, MaddpgAgent).
// The trainer, checkpoints and pretraining see only this interface, so every
// algorithm gets the same replay, demos, jump-start, DAgger, checkpoints and
// exported actors. Torch-free.
#ifndef AUVHUNT_LEARNER_TEAM_AGENT_H_
#define AUVHUNT_LEARNER_TEAM_AGENT_H_

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "learner/maddpg_config.h"
#include "learner/replay_buffer.h"
#include "learner/sac_config.h"

namespace auvhunt::learner {

// Scalars from one update (averaged over hunters).
struct UpdateStats {
  double critic_loss = 0.0;
  double actor_loss = 0.0;
  double alpha_loss = 0.0;
  // SAC: the entropy temperature; MADDPG: the exploration noise's σ.
  double alpha = 0.0;
  double entropy = 0.0;   // −mean log π (SAC only)
  double bc_loss = 0.0;   // the Q-filtered cloning term (before its weight)
  double q_filter = 0.0;  // share of demo rows the Q-filter let through
};

class TeamAgent {
 public:
  virtual ~TeamAgent() = default;

  // Actions [N][H][3] in [−1, 1] for observations [N][H][D]: the actors'
  // deterministic action when `deterministic`, an exploring one otherwise.
  virtual void Act(const std::vector<float>& obs, int num_envs, bool deterministic,
                   std::vector<float>* actions) = 0;

  // One gradient step of critics and actors on `batch`, then the Polyak
  // update of the targets; `options` adds the Q-filtered cloning term or
  // restricts the step to the critics.
  virtual UpdateStats Update(const TransitionBatch& batch, const UpdateOptions& options = {}) = 0;

  // One behaviour-cloning step of the actors on `batch`'s actions
  // (docs/model.md#learning-from-the-scripted-hunters: likelihood for SAC,
  // squared error for MADDPG). Not counted in num_updates(). Returns the loss
  // per hunter and row.
  virtual double PretrainActor(const TransitionBatch& batch) = 0;
  // One DAgger step of the actors on expert-labelled rows (`batch`'s
  // actions): squared error of the deterministic action to the label (SAC
  // adds the likelihood of the label for its spread). Counted in
  // num_updates(); returns the squared error per hunter and row.
  virtual double ImitationUpdate(const TransitionBatch& batch) = 0;
  // DAgger with the likelihood loss, counted as an update (MADDPG, which has
  // no likelihood, takes its ImitationUpdate).
  virtual double LikelihoodUpdate(const TransitionBatch& batch) = 0;

  // Networks, optimisers, counters and the generator's state into / from
  // folder `dir`. Load refuses networks of another shape (INVALID_ARGUMENT).
  virtual absl::Status Save(const std::string& dir) const = 0;
  virtual absl::Status Load(const std::string& dir) = 0;

  // Standardises the actors' input: observation number k becomes
  // (x_k − mean[k]) · scale[k] before their first layer (identity until
  // set). Saved and loaded with the networks; folded into exported actors.
  virtual void SetActorInput(const std::vector<float>& mean, const std::vector<float>& scale) = 0;

  // Writes the actors as plain float32 weights that ExportedActor loads
  // without torch (layout in exported_actor.h).
  virtual absl::Status ExportActors(const std::string& path) const = 0;
  // Outputs of the actors' last layer in the exported file: 6 (SAC: three
  // means, three log-stds) or 3 (MADDPG: the action before tanh).
  virtual int actor_outputs() const = 0;

  // A fingerprint of every parameter (sum of squares), for tests.
  virtual double ParameterChecksum() const = 0;
  virtual int64_t num_updates() const = 0;
};

}  // namespace auvhunt::learner

#endif  // AUVHUNT_LEARNER_TEAM_AGENT_H_

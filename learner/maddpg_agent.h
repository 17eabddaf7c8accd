// MADDPG for a team of hunters (Lowe et al. 2017; docs/model.md#learners): a
// deterministic tanh actor per hunter with decaying Gaussian
// exploration noise, one critic per hunter over every hunter's observation and
// action (CriticInput::kJoint; kGlobal for the `global` variant), target actors
// and critics with Polyak τ, gradient-norm clipping. Torch-free interface;
// libtorch lives in maddpg_agent.cc.
#ifndef AUVHUNT_LEARNER_MADDPG_AGENT_H_
#define AUVHUNT_LEARNER_MADDPG_AGENT_H_

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "learner/maddpg_config.h"
#include "learner/sac_config.h"
#include "learner/team_agent.h"

namespace auvhunt::learner {

class MaddpgAgent : public TeamAgent {
 public:
  // `networks` gives the sizes, learning rates (actor_lr, critic_lr), γ, τ,
  // layout, critic input and LayerNorm; its entropy fields are unused. Every
  // random number (weights, exploration noise) comes from a generator of the
  // agent's own seeded with `seed`. `central_dim` sizes the global state
  // (NeedsCentralState critics only).
  MaddpgAgent(int num_hunters, int obs_dim, const SacConfig& networks, const MaddpgConfig& config,
              uint64_t seed, int central_dim = 0);
  ~MaddpgAgent() override;
  MaddpgAgent(const MaddpgAgent&) = delete;
  MaddpgAgent& operator=(const MaddpgAgent&) = delete;

  // tanh(μ(o)) when `deterministic`; else that plus N(0, σ²) per component,
  // clipped to ±1, with σ = exploration_noise(), whose schedule then moves on
  // by num_envs transitions.
  void Act(const std::vector<float>& obs, int num_envs, bool deterministic,
           std::vector<float>* actions) override;
  // Critics: y = r + γ(1 − d)·Q'_i(o′, μ′(o′)); actors: −Q_i with only a_i
  // replaced by μ_i(o_i), plus action_l2·‖pre-tanh‖² and the Q-filtered
  // cloning term when options.bc_weight > 0
  // (docs/model.md#learning-from-the-scripted-hunters).
  UpdateStats Update(const TransitionBatch& batch, const UpdateOptions& options = {}) override;
  // Squared error of tanh(μ(o)) to the batch's actions (MADDPG's cloning).
  double PretrainActor(const TransitionBatch& batch) override;
  double ImitationUpdate(const TransitionBatch& batch) override;
  // As ImitationUpdate: a deterministic actor has no likelihood.
  double LikelihoodUpdate(const TransitionBatch& batch) override;
  absl::Status Save(const std::string& dir) const override;
  absl::Status Load(const std::string& dir) override;
  void SetActorInput(const std::vector<float>& mean, const std::vector<float>& scale) override;
  absl::Status ExportActors(const std::string& path) const override;
  int actor_outputs() const override { return 3; }
  double ParameterChecksum() const override;
  int64_t num_updates() const override;

  // The exploration noise's σ at the next stochastic Act.
  double exploration_noise() const;

 private:
  struct Impl;
  absl::Status LoadUnchecked(const std::string& dir);
  SacConfig networks_;
  MaddpgConfig config_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace auvhunt::learner

#endif  // AUVHUNT_LEARNER_MADDPG_AGENT_H_

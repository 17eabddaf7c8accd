// Soft Actor-Critic hyperparameters (docs/model.md#learners; Haarnoja et al. 2018).
// Plain data; torch-free.
#ifndef AUVHUNT_LEARNER_SAC_CONFIG_H_
#define AUVHUNT_LEARNER_SAC_CONFIG_H_

#include <string>

#include "absl/status/status.h"

namespace auvhunt::learner {

// How per-hunter networks are computed.
enum class NetworkLayout {
  kLoop,      // one module per hunter, called in a loop
  kEnsemble,  // per-hunter weights stacked, one batched matmul for all hunters
  kShared,    // one network for every hunter (parameter sharing)
};

// What each hunter's critic reads (SAC and MADDPG alike).
enum class CriticInput {
  kPaper,        // Q^i(o_i, a_1..a_H): every hunter's action (cyclic order from i)
  kIndependent,  // Q^i(o_i, a_i)
  // Q^i(g_i, o_i, a_1..a_H) (docs/model.md#learning-from-the-scripted-hunters,
  // training only): g_i the normalised global state with the hunters' blocks in
  // cyclic order from i (sim::ObservationCodec::CentralState); joint actions as
  // kPaper.
  kCentral,
  // Q^i(o_i, o_{i+1}, …, a_1..a_H) (MADDPG's critic, docs/model.md#learners):
  // every hunter's observation and action, both in cyclic order from i.
  kJoint,
  // Q^i(g_i, a_1..a_H) (MADDPG's `global` variant): the global state as
  // kCentral's, without the hunter's own observation.
  kGlobal,
};

// Whether the critic reads the global state (the minibatch must carry it).
inline bool NeedsCentralState(CriticInput critic) {
  return critic == CriticInput::kCentral || critic == CriticInput::kGlobal;
}

struct SacConfig {
  int hidden = 256;  // units per hidden layer (two layers)
  double actor_lr = 3e-4;
  double critic_lr = 3e-4;
  double alpha_lr = 3e-4;
  double gamma = 0.99;
  double tau = 0.01;  // Polyak factor (paper Table 1)
  int batch_size = 256;
  double initial_alpha = 1.0;
  double target_entropy = -3.0;                   // −|A|
  NetworkLayout layout = NetworkLayout::kShared;  // fastest update (BENCHMARKS.md)
  CriticInput critic = CriticInput::kPaper;
  bool critic_layer_norm = false;  // LayerNorm after each hidden layer of the critics
  // The soft value's −α·log π in the critics' target; false drops it
  // (--no-entropy-backup, docs/model.md#learning-from-the-scripted-hunters).
  bool entropy_backup = true;
  // Zero the actors' last layer at the start (residual actors: the mean
  // residual starts at 0).
  bool zero_actor_head = false;
  absl::Status Validate() const;
};

const char* NetworkLayoutName(NetworkLayout layout);
const char* CriticInputName(CriticInput critic);
absl::Status ParseNetworkLayout(const std::string& name, NetworkLayout* layout);
absl::Status ParseCriticInput(const std::string& name, CriticInput* critic);

// What one TeamAgent::Update does besides the plain algorithm.
struct UpdateOptions {
  // Weight λ of the Q-filtered cloning term on the rows TransitionBatch::demo
  // marks (docs/model.md#learning-from-the-scripted-hunters):
  // λ·1[Q(o, a_demo) > Q(o, μ(o))]·‖μ(o) − a_demo‖².
  double bc_weight = 0.0;
  bool critic_only = false;  // train the critics (and targets) only: critic pretraining
};

}  // namespace auvhunt::learner

#endif  // AUVHUNT_LEARNER_SAC_CONFIG_H_

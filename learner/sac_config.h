// Soft Actor-Critic hyperparameters (SPEC §6, REFERENCES §2). Plain data;
// torch-free.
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

// What each hunter's critic sees besides its own observation.
enum class CriticInput {
  kPaper,        // Q^i(o_i, a_1..a_H): every hunter's action (cyclic order from i)
  kIndependent,  // Q^i(o_i, a_i)
};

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
  absl::Status Validate() const;
};

const char* NetworkLayoutName(NetworkLayout layout);
const char* CriticInputName(CriticInput critic);
absl::Status ParseNetworkLayout(const std::string& name, NetworkLayout* layout);
absl::Status ParseCriticInput(const std::string& name, CriticInput* critic);

}  // namespace auvhunt::learner

#endif  // AUVHUNT_LEARNER_SAC_CONFIG_H_

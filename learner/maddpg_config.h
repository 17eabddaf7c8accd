// What MADDPG (Lowe et al. 2017, docs/model.md#learners) adds to
// the networks' settings it shares with SAC (SacConfig: hidden size, learning
// rates, γ, τ, batch, network layout, critic input, LayerNorm; the paper's
// Table 1 values, lr 3e-4 for actors and critics alike). Plain data;
// torch-free.
#ifndef AUVHUNT_LEARNER_MADDPG_CONFIG_H_
#define AUVHUNT_LEARNER_MADDPG_CONFIG_H_

#include <cstdint>

#include "absl/status/status.h"

namespace auvhunt::learner {

struct MaddpgConfig {
  // Gaussian exploration noise on the deterministic action (then clipped to
  // ±1): σ falls linearly from noise_start to noise_end over the first
  // noise_decay_transitions transitions the agent acts in (the continuous
  // ports' 0.1 sits between the two).
  double noise_start = 0.3;
  double noise_end = 0.05;
  int64_t noise_decay_transitions = 300000;
  // Gradient-norm clip of critics and actors: one norm over all of a team
  // network's parameters (every hunter's, with the loop or ensemble layout),
  // at openai/maddpg's 0.5 (which clips each variable by its own norm).
  double grad_clip = 0.5;
  // Weight of the squared pre-tanh action in the actors' loss (openai's
  // 1e-3): keeps the actors off tanh's flat tails.
  double action_l2 = 1e-3;
  absl::Status Validate() const;
};

}  // namespace auvhunt::learner

#endif  // AUVHUNT_LEARNER_MADDPG_CONFIG_H_

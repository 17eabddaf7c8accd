// The on-policy learner's settings (MAPPO, docs/learner.md#mappo). Plain data
// with documented defaults; torch-free.
#ifndef AUVHUNT_LEARNER_MAPPO_CONFIG_H_
#define AUVHUNT_LEARNER_MAPPO_CONFIG_H_

#include <cstdint>

#include "absl/status/status.h"

namespace auvhunt::learner {

struct MappoConfig {
  int rollout_steps = 128;  // T: steps of every env per rollout, [1, 100000]
  int epochs = 5;           // passes over a rollout, [1, 100]
  int minibatches = 4;      // per epoch, [1, 4096]
  double clip = 0.2;        // ε of the clipped ratio, (0, 1)
  double lr = 5e-4;         // Adam, actor and value
  double adam_eps = 1e-5;
  // Weight of the Gaussian's entropy. 0.01 (MAPPO's) was measured to let
  // log σ grow to 1.5 within 3 M env-steps, actions saturating (RESULTS.md).
  double entropy_coef = 0.001;
  double value_coef = 1.0;      // weight of the value loss
  double huber_delta = 10.0;    // the value loss's Huber threshold
  double max_grad_norm = 10.0;  // gradient-norm clip (0 = none)
  double gamma = 0.99;
  double lambda = 0.95;                     // GAE
  int hidden = 128;                         // units of both hidden layers, actor and value
  double initial_log_std = 0.0;             // the Gaussian's state-independent log σ at the start
  bool value_norm = true;                   // normalise value targets by their running moments
  int64_t env_steps = 20000000;             // budget: stop after this many env-steps
  int64_t eval_every_steps = 500000;        // env-steps between milestone evaluations (0 = never)
  int64_t checkpoint_every_steps = 500000;  // env-steps between checkpoints (0 = only at the end)
  // INVALID_ARGUMENT naming the field.
  absl::Status Validate() const;
};

}  // namespace auvhunt::learner

#endif  // AUVHUNT_LEARNER_MAPPO_CONFIG_H_

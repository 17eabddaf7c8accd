// Minibatches for SAC updates: drawn from the online replay and, when the
// run has demonstrations, a fixed share from their rendered rows (RLPD's
// symmetric sampling, docs/model.md#learning-from-the-scripted-hunters), marked
// for the Q-filtered cloning term; with a central critic every row gets its
// hunters' central states (sim::ObservationCodec::CentralState). Also the
// pretraining that runs before online training. Torch-free.
#ifndef AUVHUNT_LEARNER_MINIBATCH_H_
#define AUVHUNT_LEARNER_MINIBATCH_H_

#include <memory>
#include <random>
#include <string>

#include "absl/status/status.h"
#include "learner/replay_buffer.h"
#include "learner/team_agent.h"
#include "sim/env_config.h"
#include "sim/observation_codec.h"

namespace auvhunt::learner {

// Demonstrations in a training run
// (docs/model.md#learning-from-the-scripted-hunters). Fine-tuning never uses
// them.
struct DemoConfig {
  std::shared_ptr<const ReplayBuffer> rows;  // rendered demo transitions; null = none
  std::string file;                          // the demo file (recorded in checkpoints)
  std::string view;                          // the predictor slot the rows went through
  double fraction = 0.5;                     // share of every minibatch from the demos, [0, 1]
  int pretrain_actor_steps = 0;              // behaviour-cloning steps before online training
  int pretrain_critic_steps = 0;             // then TD steps of the critics on demo batches
  double bc_weight = 0.0;                    // λ of the Q-filtered cloning term, ≥ 0
  int bc_anneal_episodes = 0;  // λ falls linearly to 0 over these episodes (0 = constant)
  bool active() const { return rows != nullptr && rows->size() > 0; }
  // The cloning weight after `episodes` training episodes.
  double BcWeightAt(int episodes) const;
  // INVALID_ARGUMENT naming the field ("demo_fraction", ...).
  absl::Status Validate() const;
};

class MinibatchSampler {
 public:
  // `spec` sizes the central states; `central` says whether to fill them.
  MinibatchSampler(const sim::EnvSpec& spec, bool central, const DemoConfig& demos);

  // True when `online` (and the demos) can fill a batch of `size`.
  bool Ready(const ReplayBuffer& online, int size) const;
  // Draws `size` rows: round(fraction · size) from the demos (marked in
  // batch->demo), the rest from `online`.
  void Sample(const ReplayBuffer& online, int size, std::mt19937_64* rng, TransitionBatch* batch);
  // Draws `size` rows from the demos only.
  void SampleDemos(int size, std::mt19937_64* rng, TransitionBatch* batch);

 private:
  void FillCentral(TransitionBatch* batch) const;
  // Rows of a batch of `size` that come from the demos.
  int FromDemos(int size) const;

  sim::ObservationCodec codec_;
  int num_hunters_, global_dim_;
  bool central_;
  DemoConfig demos_;
  TransitionBatch demo_part_;
};

// Pretraining on the demos before online training: behaviour cloning of the
// actors, then TD steps of the critics; prints a line per phase unless
// `quiet`.
void Pretrain(const DemoConfig& demos, int batch_size, MinibatchSampler* sampler, TeamAgent* agent,
              std::mt19937_64* rng, bool quiet);

}  // namespace auvhunt::learner

#endif  // AUVHUNT_LEARNER_MINIBATCH_H_

// Learned predictors of the hunters' group state
// (docs/model.md#the-predictor-slot): `ssig`, the Super-Sampling Info-GAN after
// Causal InfoGAN (Kurutach et al. 2018), and `mlp`, a supervised regressor trained on
// exactly the same data. Both learn online from pairs of consecutive group
// states that have arrived over the acoustic link, and predict the group state
// `horizon` steps after the newest pair. Torch-free interface; libtorch lives
// in the .cc files.
#ifndef AUVHUNT_LEARNER_GROUP_PREDICTOR_H_
#define AUVHUNT_LEARNER_GROUP_PREDICTOR_H_

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace auvhunt::learner {

// Sizes and training settings. Plain data with documented defaults.
struct GroupPredictorConfig {
  std::string kind = "ssig";     // ssig | mlp
  int state_dim = 42;            // 7 numbers per hunter (group_state.h)
  int hidden = 128;              // units per hidden layer (two layers) of every network
  int code_dim = 7;              // ssig: latent code u (Causal InfoGAN default c = 7)
  int noise_dim = 2;             // ssig: generator noise z (Causal InfoGAN default)
  double info_weight = 0.1;      // ssig: λ on the mutual-information bound
  double lr = 2e-4;              // Adam learning rate (ssig: betas 0.5, 0.999)
  int batch_size = 100;          // pairs per training minibatch
  int capacity = 200000;         // stored pairs (oldest overwritten)
  int fit_steps = 5;             // ssig: gradient steps of the latent fit per prediction
  double fit_lr = 0.05;          // ssig: step size of the latent fit
  double accept_epsilon = 0.75;  // ssig: accept when the fit's L2 error < ε, else hold
  uint64_t seed = 1;
  absl::Status Validate() const;  // INVALID_ARGUMENT naming the field
};

// Scalars of one training minibatch.
struct GroupTrainStats {
  double generator_loss = 0.0;      // ssig: non-saturating GAN loss + λ·info terms; mlp: MSE
  double discriminator_loss = 0.0;  // ssig only
  double info_loss = 0.0;           // ssig only: −log ρ terms of the bound
};

// One learned group predictor. Not thread-safe.
class GroupPredictor {
 public:
  virtual ~GroupPredictor() = default;

  virtual const GroupPredictorConfig& config() const = 0;

  // Stores one pair of consecutive group states (state_dim numbers each)
  // that has arrived: both steps are at most t − L of the episode they
  // come from. The caller guarantees that; the predictor never sees
  // anything else.
  virtual void AddPair(const float* state, const float* next_state) = 0;
  virtual int64_t num_pairs() const = 0;  // pairs stored so far (all time)

  // One minibatch update from the stored pairs; does nothing (zero stats)
  // while fewer than batch_size pairs are stored.
  virtual GroupTrainStats TrainStep() = 0;
  virtual int64_t num_train_steps() const = 0;

  // For `count` pairs (state, next_state), each [count][state_dim], writes
  // the group state `horizon` ≥ 0 steps after next_state into `out`
  // ([count][state_dim]) and whether the prediction was accepted
  // (`accepted`, [count]). Rejected rows hold next_state (the `hold`
  // fallback); horizon 0 returns next_state, accepted.
  virtual void Predict(const float* state, const float* next_state, int count, int horizon,
                       float* out, uint8_t* accepted) = 0;

  // Networks, optimisers and the stored pairs into / from folder `dir`
  // (files prefixed with the kind). Load fails with INVALID_ARGUMENT naming
  // the mismatch when the saved sizes differ from config(); a folder without
  // the pairs file (<kind>_pairs.bin, left out of exported results) loads
  // the networks with no stored pairs.
  virtual absl::Status Save(const std::string& dir) const = 0;
  virtual absl::Status Load(const std::string& dir) = 0;
};

}  // namespace auvhunt::learner

#endif  // AUVHUNT_LEARNER_GROUP_PREDICTOR_H_

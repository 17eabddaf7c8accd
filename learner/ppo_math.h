// The arithmetic of the on-policy learner (docs/learner.md#mappo), torch-free
// so it can be checked against hand-computed values: generalised advantage
// estimation across the batched env's same-step auto-reset, the running
// normalisation of value targets, and reference forms of the Gaussian
// log-probability and the clipped surrogate that MappoAgent computes in
// libtorch.
#ifndef AUVHUNT_LEARNER_PPO_MATH_H_
#define AUVHUNT_LEARNER_PPO_MATH_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/status.h"

namespace auvhunt::learner {

// One rollout of T steps of J independent streams (env × hunter), row-major
// [T][J]. `next_value[t][j]` is V of the state after step t: V(s_{t+1}) in the
// same episode, V on the final observation where the step ended the episode
// by the time limit (truncated), anything where it terminated (ignored);
// at t = T − 1 of a running episode, V on the rollout's last observation.
// `ended[t][j]` (terminated or truncated) stops the λ-chain there.
struct GaeInputs {
  int steps = 0, streams = 0;
  double gamma = 0.99, lambda = 0.95;
  std::vector<float> reward, value, next_value;
  std::vector<uint8_t> terminated, ended;
};

// A_t = δ_t + γλ(1 − ended_t)·A_{t+1}, δ_t = r_t + γ(1 − terminated_t)·next_value_t
// − V_t; returns R_t = A_t + V_t. Both [T][J].
void ComputeGae(const GaeInputs& in, std::vector<float>* advantages, std::vector<float>* returns);

// A batch's sum, sum of squares and count (in double), what ranks all-reduce
// to get the union's moments.
struct Sums {
  double sum = 0.0, sum_sq = 0.0, count = 0.0;
};
Sums SumsOf(const std::vector<float>& values);

// Running mean and variance of value targets (MAPPO's ValueNorm): debiased
// exponential moving averages with weight `beta` per batch.
class ValueNorm {
 public:
  explicit ValueNorm(double beta = 0.99999) : beta_(beta) {}
  // Folds a batch of targets into the statistics.
  void Update(const std::vector<float>& targets);
  // Folds a batch given by its mean and mean square (the ranks' batches
  // all-reduced, docs/distributed.md).
  void UpdateMoments(double batch_mean, double batch_mean_sq);
  double mean() const;
  double stddev() const;  // at least 1e-2
  float Normalize(float x) const { return static_cast<float>((x - mean()) / stddev()); }
  float Denormalize(float x) const { return static_cast<float>(x * stddev() + mean()); }
  // "mean mean_sq debias" as text, and back (INVALID_ARGUMENT naming `value_norm`).
  std::string Save() const;
  absl::Status Restore(const std::string& text);

 private:
  double beta_;
  double mean_ = 0.0, mean_sq_ = 0.0, debias_ = 0.0;
};

// log N(u; mean, exp(log_std)) summed over `dims` numbers: the probability of
// the pre-tanh sample, whose ratio between two policies equals that of the
// squashed action (the tanh Jacobian cancels).
double GaussianLogProb(const float* u, const float* mean, const float* log_std, int dims);

// The entropy of a diagonal Gaussian with these log standard deviations.
double GaussianEntropy(const float* log_std, int dims);

// PPO's clipped surrogate, averaged: −mean min(ρ·A, clip(ρ, 1 − ε, 1 + ε)·A).
double ClippedSurrogateLoss(const std::vector<float>& ratio, const std::vector<float>& advantage,
                            double clip);

// Huber loss with threshold δ, averaged.
double HuberLoss(const std::vector<float>& error, double delta);

}  // namespace auvhunt::learner

#endif  // AUVHUNT_LEARNER_PPO_MATH_H_

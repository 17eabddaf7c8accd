// Residual hunters (docs/model.md#learning-from-the-scripted-hunters): a
// BatchedEnv over another whose actions are residuals on a base policy. Each
// step drives the inner env with clip(a_base + scale·a, −1, 1), a_base the base
// policy's actions on the inner env's observations (the world's view, before
// any predictor slot), and appends every hunter's a_base (clipped to [−1, 1])
// to its observation, so a learner's actor sees o_i ⊕ a_base,i and its replay
// stores a_base and a_base′ (the base is stateful and cannot be asked again in
// an update). A final observation carries the base action of the episode's last
// step: the base is never asked about a state it does not act in.
#ifndef AUVHUNT_SIM_RESIDUAL_ENV_H_
#define AUVHUNT_SIM_RESIDUAL_ENV_H_

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"
#include "sim/batched_env.h"
#include "sim/policy.h"

namespace auvhunt::sim {

struct ResidualConfig {
  std::shared_ptr<Policy> base;  // the base hunters (a scripted variant); required
  std::string base_name;         // recorded with the actors: a scripted variant
  double scale = 0.3;            // residual scale, (0, 1]
  // INVALID_ARGUMENT naming "residual_scale" or "residual".
  absl::Status Validate() const;
};

class ResidualEnv : public BatchedEnv {
 public:
  // `inner` must outlive the result.
  static absl::StatusOr<std::unique_ptr<ResidualEnv>> Create(BatchedEnv* inner,
                                                             ResidualConfig config);

  // The inner spec with three more observation numbers per hunter:
  // base_du, base_dw, base_dpsi.
  const EnvSpec& spec() const override { return spec_; }
  int num_envs() const override { return inner_->num_envs(); }
  absl::Status Reset(BatchStep* out) override;
  absl::Status ResetEnvs(const std::vector<int>& envs, BatchStep* out) override;
  absl::Status Step(const std::vector<float>& actions, BatchStep* out) override;
  absl::Status SetDifficultyChooser(DifficultyChooser chooser) override {
    return inner_->SetDifficultyChooser(std::move(chooser));
  }

  // The base actions of the last Reset or Step ([N][H][3], as the base gave them).
  const std::vector<float>& base_actions() const { return base_; }

 private:
  ResidualEnv(BatchedEnv* inner, ResidualConfig config);
  // Asks the base about `out` (the inner env's output, the world's view) and
  // widens its observations by the base actions.
  void Augment(bool after_step, BatchStep* out);

  BatchedEnv* inner_;
  ResidualConfig config_;
  EnvSpec spec_;
  std::vector<float> base_, last_base_, combined_;
  std::vector<float> scratch_;  // the unwidened observations
};

}  // namespace auvhunt::sim

#endif  // AUVHUNT_SIM_RESIDUAL_ENV_H_

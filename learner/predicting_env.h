// The predictor slot between the world and the policy (SPEC §7): a
// BatchedEnv that wraps another and rewrites each hunter's view of its
// collaborators (and their centroid) with a StatePredictor's estimate of
// where they are now, from the packets the delay has delivered. The
// packets are the true states of the steps the information ages name, read
// from the global state the wrapped env reports (it must report it).
// Rewards, flags and the global state pass through unchanged.
#ifndef AUVHUNT_LEARNER_PREDICTING_ENV_H_
#define AUVHUNT_LEARNER_PREDICTING_ENV_H_

#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "geometry/box.h"
#include "learner/predictors.h"
#include "sim/batched_env.h"
#include "sim/delay.h"

namespace auvhunt::learner {

class PredictingEnv : public sim::BatchedEnv {
 public:
  // `inner` must outlive this; `volume`, `relative_bearing` and `delay` are
  // those of its episodes. INVALID_ARGUMENT for an unknown predictor.
  static absl::StatusOr<std::unique_ptr<PredictingEnv>> Create(sim::BatchedEnv* inner,
                                                               const std::string& predictor,
                                                               const geometry::Box& volume,
                                                               bool relative_bearing,
                                                               const sim::DelayConfig& delay);

  ~PredictingEnv() override;

  const sim::EnvSpec& spec() const override { return inner_->spec(); }
  int num_envs() const override { return inner_->num_envs(); }
  absl::Status Reset(sim::BatchStep* out) override;
  absl::Status ResetEnvs(const std::vector<int>& envs, sim::BatchStep* out) override;
  absl::Status Step(const std::vector<float>& actions, sim::BatchStep* out) override;

 private:
  struct EnvState;
  PredictingEnv(sim::BatchedEnv* inner, std::string predictor, const geometry::Box& volume,
                bool relative_bearing, const sim::DelayConfig& delay);
  // Starts env k's history at the state in `global` (a new episode).
  void StartEpisode(int k, const float* global);
  // Appends the step's true states to env k's history.
  void Record(int k, const float* global);
  // Rewrites the collaborator fields of env k's observation rows `obs`
  // ([H][D]) from its history, as of its newest recorded step.
  void Rewrite(int k, float* obs);
  absl::Status CheckGlobal(const sim::BatchStep& step) const;

  sim::BatchedEnv* inner_;
  std::string predictor_name_;
  geometry::Box volume_;
  bool relative_bearing_;
  sim::DelayConfig delay_;
  std::vector<std::unique_ptr<EnvState>> envs_;
};

}  // namespace auvhunt::learner

#endif  // AUVHUNT_LEARNER_PREDICTING_ENV_H_

// The predictor slot between the world and the policy
// (docs/model.md#the-predictor-slot): a BatchedEnv that wraps another and
// rewrites each hunter's view of its collaborators (and their centroid) with a
// StatePredictor's estimate of where they are now, from the packets the delay
// has delivered (learner/predictor_slot.h does the rewriting). The packets are
// the true states of the steps the information ages name, read from the
// global state the wrapped env reports (it must report it). Rewards, flags and
// the global state pass through unchanged.
#ifndef AUVHUNT_LEARNER_PREDICTING_ENV_H_
#define AUVHUNT_LEARNER_PREDICTING_ENV_H_

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"
#include "learner/predictor_slot.h"
#include "sim/batched_env.h"

namespace auvhunt::learner {

class PredictingEnv : public sim::BatchedEnv {
 public:
  // `inner` must outlive this; its spec gives the volume, the observation
  // variant and the channel. INVALID_ARGUMENT as PredictorSlot::Create.
  static absl::StatusOr<std::unique_ptr<PredictingEnv>> Create(sim::BatchedEnv* inner,
                                                               const std::string& predictor,
                                                               GroupPredictorUse group = {});

  // True for the names that need a GroupPredictor (ssig, mlp).
  static bool IsLearned(const std::string& predictor) {
    return PredictorSlot::IsLearned(predictor);
  }

  // The slot a checkpoint's actors were trained with: for ssig and mlp the
  // model (default sizes, state_dim 7·hunters) is loaded from `checkpoint`,
  // frozen unless `learn`.
  static absl::StatusOr<std::unique_ptr<PredictingEnv>> ForCheckpoint(sim::BatchedEnv* inner,
                                                                      const std::string& predictor,
                                                                      const std::string& checkpoint,
                                                                      bool learn = false);

  // The learned predictor, if any (null for the per-mate ones).
  const std::shared_ptr<GroupPredictor>& model() const { return slot_->model(); }

  ~PredictingEnv() override;

  const sim::EnvSpec& spec() const override { return inner_->spec(); }
  int num_envs() const override { return inner_->num_envs(); }
  absl::Status Reset(sim::BatchStep* out) override;
  absl::Status ResetEnvs(const std::vector<int>& envs, sim::BatchStep* out) override;
  absl::Status Step(const std::vector<float>& actions, sim::BatchStep* out) override;
  absl::Status SetDifficultyChooser(sim::DifficultyChooser chooser) override {
    return inner_->SetDifficultyChooser(std::move(chooser));
  }

  const PredictionStats& stats() const { return slot_->stats(); }
  // Stops (or resumes) feeding and training the learned predictor.
  void set_learning(bool learn) { slot_->set_learning(learn); }

 private:
  PredictingEnv(sim::BatchedEnv* inner, std::unique_ptr<PredictorSlot> slot);

  sim::BatchedEnv* inner_;
  std::unique_ptr<PredictorSlot> slot_;
};

}  // namespace auvhunt::learner

#endif  // AUVHUNT_LEARNER_PREDICTING_ENV_H_

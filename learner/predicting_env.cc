#include "learner/predicting_env.h"

#include <utility>

#include "common/status_macros.h"
#include "learner/group_predictor_factory.h"
#include "learner/group_state.h"

namespace auvhunt::learner {

PredictingEnv::PredictingEnv(sim::BatchedEnv* inner, std::unique_ptr<PredictorSlot> slot)
    : inner_(inner), slot_(std::move(slot)) {}

PredictingEnv::~PredictingEnv() = default;

absl::StatusOr<std::unique_ptr<PredictingEnv>> PredictingEnv::Create(sim::BatchedEnv* inner,
                                                                     const std::string& predictor,
                                                                     GroupPredictorUse group) {
  ASSIGN_OR_RETURN(auto slot, PredictorSlot::Create(inner->spec(), inner->num_envs(), predictor,
                                                    std::move(group)));
  return std::unique_ptr<PredictingEnv>(new PredictingEnv(inner, std::move(slot)));
}

absl::StatusOr<std::unique_ptr<PredictingEnv>> PredictingEnv::ForCheckpoint(
    sim::BatchedEnv* inner, const std::string& predictor, const std::string& checkpoint,
    bool learn) {
  GroupPredictorUse use;
  use.learn = learn;
  if (IsLearned(predictor)) {
    GroupPredictorConfig config;
    config.kind = predictor;
    config.state_dim = kGroupNumbersPerHunter * inner->spec().num_hunters;
    ASSIGN_OR_RETURN(auto model, MakeGroupPredictor(config));
    RETURN_IF_ERROR(model->Load(checkpoint));
    use.model = std::move(model);
  }
  return Create(inner, predictor, std::move(use));
}

absl::Status PredictingEnv::Reset(sim::BatchStep* out) {
  RETURN_IF_ERROR(inner_->Reset(out));
  std::vector<int> all(num_envs());
  for (int k = 0; k < num_envs(); ++k) all[k] = k;
  return slot_->Started(all, out);
}

absl::Status PredictingEnv::ResetEnvs(const std::vector<int>& envs, sim::BatchStep* out) {
  RETURN_IF_ERROR(inner_->ResetEnvs(envs, out));
  return slot_->Started(envs, out);
}

absl::Status PredictingEnv::Step(const std::vector<float>& actions, sim::BatchStep* out) {
  RETURN_IF_ERROR(inner_->Step(actions, out));
  return slot_->Stepped(out);
}

}  // namespace auvhunt::learner

// The `mlp` group predictor (docs/model.md#the-predictor-slot): a supervised
// residual one-step model trained on the same pairs as `ssig`, the test of "is
// the GAN needed". Torch-free declaration; libtorch is in the .cc.
#ifndef AUVHUNT_LEARNER_MLP_PREDICTOR_H_
#define AUVHUNT_LEARNER_MLP_PREDICTOR_H_

#include <memory>

#include "learner/group_predictor.h"

namespace auvhunt::learner {

// A new `mlp` predictor seeded from config.seed. `config` must be valid
// (GroupPredictorConfig::Validate); MakeGroupPredictor checks it first.
std::unique_ptr<GroupPredictor> MakeMlpPredictor(const GroupPredictorConfig& config);

}  // namespace auvhunt::learner

#endif  // AUVHUNT_LEARNER_MLP_PREDICTOR_H_

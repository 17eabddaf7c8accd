// The `ssig` group predictor (docs/model.md#the-predictor-slot): Super-Sampling
// Info-GAN after Causal InfoGAN (Kurutach et al. 2018). Torch-free declaration;
// libtorch is in the .cc.
#ifndef AUVHUNT_LEARNER_SSIG_PREDICTOR_H_
#define AUVHUNT_LEARNER_SSIG_PREDICTOR_H_

#include <memory>

#include "learner/group_predictor.h"

namespace auvhunt::learner {

// A new `ssig` predictor seeded from config.seed. `config` must be valid
// (GroupPredictorConfig::Validate); MakeGroupPredictor checks it first.
std::unique_ptr<GroupPredictor> MakeSsigPredictor(const GroupPredictorConfig& config);

}  // namespace auvhunt::learner

#endif  // AUVHUNT_LEARNER_SSIG_PREDICTOR_H_

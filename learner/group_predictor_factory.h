// Makes a learned group predictor by its kind (learner/group_predictor.h):
// ssig or mlp. It knows the predictors, so the interface does not.
#ifndef AUVHUNT_LEARNER_GROUP_PREDICTOR_FACTORY_H_
#define AUVHUNT_LEARNER_GROUP_PREDICTOR_FACTORY_H_

#include <memory>

#include "absl/status/statusor.h"
#include "learner/group_predictor.h"

namespace auvhunt::learner {

// INVALID_ARGUMENT for an unknown kind or a bad config.
absl::StatusOr<std::unique_ptr<GroupPredictor>> MakeGroupPredictor(
    const GroupPredictorConfig& config);

}  // namespace auvhunt::learner

#endif  // AUVHUNT_LEARNER_GROUP_PREDICTOR_FACTORY_H_

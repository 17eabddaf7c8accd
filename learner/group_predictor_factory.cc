#include "learner/group_predictor_factory.h"

#include "learner/mlp_predictor.h"
#include "learner/ssig_predictor.h"

namespace auvhunt::learner {

absl::StatusOr<std::unique_ptr<GroupPredictor>> MakeGroupPredictor(
    const GroupPredictorConfig& config) {
  if (absl::Status s = config.Validate(); !s.ok()) return s;
  if (config.kind == "mlp") return MakeMlpPredictor(config);
  return MakeSsigPredictor(config);
}

}  // namespace auvhunt::learner

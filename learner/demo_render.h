// Rendering demonstrations through a predictor slot
// (docs/model.md#learning-from-the-scripted-hunters): the stored world-view
// episodes are replayed through a PredictingEnv of the training run's
// predictor, so the rows hold what the run's actor would have seen, then fill a
// replay buffer. Torch-free interface.
#ifndef AUVHUNT_LEARNER_DEMO_RENDER_H_
#define AUVHUNT_LEARNER_DEMO_RENDER_H_

#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "learner/demo_file.h"
#include "learner/group_predictor.h"
#include "learner/replay_buffer.h"

namespace auvhunt::learner {

// What the rendered rows show.
struct RenderedDemos {
  std::shared_ptr<ReplayBuffer> rows;  // every transition, in episode order
  std::string view;                    // the slot they went through, e.g. "kalman", "hold"
  int episodes = 0;
  int successes = 0;
};

// Renders `demos` through predictor `predictor` (hold, dead_reckoning,
// kalman, oracle; ssig and mlp through `frozen`, a trained model that is not
// updated, or — when null — the hold view, which `view` then says).
absl::StatusOr<RenderedDemos> RenderDemos(const DemoSet& demos, const std::string& predictor,
                                          std::shared_ptr<GroupPredictor> frozen);

}  // namespace auvhunt::learner

#endif  // AUVHUNT_LEARNER_DEMO_RENDER_H_

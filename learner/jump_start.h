// Jump-start (docs/model.md#learning-from-the-scripted-hunters): a guide policy
// (the scripted hunters) acts for the first H steps of every training episode
// and the learner for the rest; the guide is called every step so that its
// memory of the episode stays current. H starts at JumpStartConfig::steps and
// drops by `drop` each time the success over the last `window` training
// episodes reaches `drop_success` (the window is cleared after each drop), down
// to 0. The guide's transitions go into the replay like the learner's;
// evaluations and fine-tuning never use a guide.
#ifndef AUVHUNT_LEARNER_JUMP_START_H_
#define AUVHUNT_LEARNER_JUMP_START_H_

#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "sim/batched_env.h"
#include "sim/policy.h"

namespace auvhunt::learner {

struct JumpStartConfig {
  std::shared_ptr<sim::Policy> guide;   // null = no jump-start
  std::string guide_name = "scripted";  // recorded in checkpoints and results
  int steps = 200;                      // H at the start, in [0, max_steps]
  int drop = 20;                        // H falls by this much ...
  int window = 100;                     // ... when success over this many episodes ...
  double drop_success = 0.6;            // ... reaches this share
  // INVALID_ARGUMENT naming the field ("guide_steps" for steps outside
  // [0, max_steps]).
  absl::Status Validate(int max_steps) const;
};

class JumpStart {
 public:
  JumpStart(const JumpStartConfig& config, int num_envs);

  bool active() const { return config_.guide != nullptr; }
  // The handover step H now.
  int handover() const { return handover_; }

  // Asks the guide for its actions on `step` and, for every env whose
  // episode is still before the handover, puts them in `actions`
  // ([N][H][3], the learner's otherwise).
  void Apply(const sim::BatchStep& step, std::vector<float>* actions);
  // Advances the envs' episode clocks past `next` (a step's output) and
  // counts the episodes that ended towards the next drop of H.
  void Advance(const sim::BatchStep& next);

  // The state a checkpoint keeps: H and the window ("0110…", oldest first).
  std::string SaveWindow() const;
  void Restore(int handover, const std::string& window);

 private:
  JumpStartConfig config_;
  int handover_;
  std::vector<int> episode_step_;  // per env: steps taken in its episode
  std::deque<int> window_;         // outcomes since the last drop (1 = capture)
  std::vector<float> guide_actions_;
};

}  // namespace auvhunt::learner

#endif  // AUVHUNT_LEARNER_JUMP_START_H_

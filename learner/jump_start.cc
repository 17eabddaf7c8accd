#include "learner/jump_start.h"

#include <algorithm>

#include "absl/strings/str_cat.h"

namespace auvhunt::learner {

absl::Status JumpStartConfig::Validate(int max_steps) const {
  if (guide == nullptr) return absl::OkStatus();
  if (steps < 0 || steps > max_steps) {
    return absl::InvalidArgumentError(
        absl::StrCat("guide_steps: must be in [0, ", max_steps, "] (the layout's max_steps)"));
  }
  if (drop < 0) return absl::InvalidArgumentError("guide_drop: must be >= 0");
  if (window < 1) return absl::InvalidArgumentError("guide_window: must be >= 1");
  if (!(drop_success > 0.0 && drop_success <= 1.0)) {
    return absl::InvalidArgumentError("guide_drop_success: must be in (0, 1]");
  }
  return absl::OkStatus();
}

JumpStart::JumpStart(const JumpStartConfig& config, int num_envs)
    : config_(config), handover_(config.guide ? config.steps : 0), episode_step_(num_envs, 0) {}

void JumpStart::Apply(const sim::BatchStep& step, std::vector<float>* actions) {
  if (!active()) return;
  config_.guide->Act(step, &guide_actions_);
  const size_t per_env = actions->size() / episode_step_.size();
  for (size_t k = 0; k < episode_step_.size(); ++k) {
    if (episode_step_[k] >= handover_) continue;
    std::copy_n(guide_actions_.begin() + k * per_env, per_env, actions->begin() + k * per_env);
  }
}

void JumpStart::Advance(const sim::BatchStep& next) {
  for (int& t : episode_step_) ++t;
  for (const auto& e : next.ended) {
    episode_step_[e.env] = 0;  // the env already runs its next episode
    if (!active()) continue;
    window_.push_back(e.outcome == sim::Outcome::kCapture);
    if (static_cast<int>(window_.size()) > config_.window) window_.pop_front();
    const int successes = static_cast<int>(std::count(window_.begin(), window_.end(), 1));
    if (static_cast<int>(window_.size()) == config_.window && handover_ > 0 &&
        successes >= config_.drop_success * config_.window) {
      handover_ = std::max(0, handover_ - config_.drop);
      window_.clear();
    }
  }
}

std::string JumpStart::SaveWindow() const {
  std::string s;
  for (int w : window_) s.push_back(w ? '1' : '0');
  return s;
}

void JumpStart::Restore(int handover, const std::string& window) {
  handover_ = handover;
  window_.clear();
  for (char c : window) window_.push_back(c == '1');
}

}  // namespace auvhunt::learner

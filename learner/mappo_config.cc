#include "learner/mappo_config.h"

#include <cmath>

#include "absl/strings/str_cat.h"

namespace auvhunt::learner {
namespace {

absl::Status Range(const char* field, double x, double low, double high) {
  if (std::isfinite(x) && x >= low && x <= high) return absl::OkStatus();
  return absl::InvalidArgumentError(
      absl::StrCat(field, ": must be in [", low, ", ", high, "], got ", x));
}

}  // namespace

absl::Status MappoConfig::Validate() const {
  for (auto s :
       {Range("rollout_steps", rollout_steps, 1, 100000), Range("epochs", epochs, 1, 100),
        Range("minibatches", minibatches, 1, 4096), Range("clip", clip, 1e-6, 0.999),
        Range("lr", lr, 1e-8, 1.0), Range("adam_eps", adam_eps, 1e-12, 1.0),
        Range("entropy_coef", entropy_coef, 0, 10), Range("value_coef", value_coef, 0, 100),
        Range("huber_delta", huber_delta, 1e-6, 1e6), Range("max_grad_norm", max_grad_norm, 0, 1e6),
        Range("gamma", gamma, 0, 1), Range("lambda", lambda, 0, 1),
        Range("hidden", hidden, 1, 4096), Range("initial_log_std", initial_log_std, -5, 2),
        Range("env_steps", static_cast<double>(env_steps), 1, 1e12),
        Range("eval_every_steps", static_cast<double>(eval_every_steps), 0, 1e12),
        Range("checkpoint_every_steps", static_cast<double>(checkpoint_every_steps), 0, 1e12)}) {
    if (!s.ok()) return s;
  }
  return absl::OkStatus();
}

}  // namespace auvhunt::learner

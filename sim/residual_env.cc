#include "sim/residual_env.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "absl/strings/str_cat.h"

namespace auvhunt::sim {
namespace {

// Rows of `from` ([N][H][D]) with the clipped base actions ([N][H][3]) appended.
void Widen(const std::vector<float>& from, const std::vector<float>& base, int rows, int d,
           std::vector<float>* to) {
  to->resize(static_cast<size_t>(rows) * (d + 3));
  for (int r = 0; r < rows; ++r) {
    std::copy_n(from.begin() + static_cast<size_t>(r) * d, d,
                to->begin() + static_cast<size_t>(r) * (d + 3));
    for (int k = 0; k < 3; ++k) {
      (*to)[static_cast<size_t>(r) * (d + 3) + d + k] = std::clamp(base[r * 3 + k], -1.0f, 1.0f);
    }
  }
}

}  // namespace

absl::Status ResidualConfig::Validate() const {
  if (base == nullptr) return absl::InvalidArgumentError("residual: a base policy is required");
  if (!(scale > 0.0 && scale <= 1.0)) {
    return absl::InvalidArgumentError("residual_scale: must be in (0, 1]");
  }
  return absl::OkStatus();
}

absl::StatusOr<std::unique_ptr<ResidualEnv>> ResidualEnv::Create(BatchedEnv* inner,
                                                                 ResidualConfig config) {
  if (absl::Status s = config.Validate(); !s.ok()) return s;
  return std::unique_ptr<ResidualEnv>(new ResidualEnv(inner, std::move(config)));
}

ResidualEnv::ResidualEnv(BatchedEnv* inner, ResidualConfig config)
    : inner_(inner), config_(std::move(config)), spec_(inner->spec()) {
  for (const char* name : {"base_du", "base_dw", "base_dpsi"}) {
    spec_.observation.push_back({name, -1.0f, 1.0f});
  }
}

void ResidualEnv::Augment(bool after_step, BatchStep* out) {
  const int n = num_envs(), h = spec_.num_hunters, d = inner_->spec().observation_size();
  std::swap(last_base_, base_);
  config_.base->Act(*out, &base_);  // the world's view, before widening
  scratch_.swap(out->observation);
  Widen(scratch_, base_, n * h, d, &out->observation);
  if (after_step) {
    // Final observations (valid where an episode ended) with the base action
    // of that episode's last step.
    scratch_.swap(out->final_observation);
    Widen(scratch_, last_base_, n * h, d, &out->final_observation);
  } else {
    out->final_observation = out->observation;
  }
}

absl::Status ResidualEnv::Reset(BatchStep* out) {
  if (absl::Status s = inner_->Reset(out); !s.ok()) return s;
  Augment(false, out);
  return absl::OkStatus();
}

absl::Status ResidualEnv::ResetEnvs(const std::vector<int>& envs, BatchStep* out) {
  if (absl::Status s = inner_->ResetEnvs(envs, out); !s.ok()) return s;
  Augment(false, out);
  return absl::OkStatus();
}

absl::Status ResidualEnv::Step(const std::vector<float>& actions, BatchStep* out) {
  if (actions.size() != base_.size()) {
    return absl::InvalidArgumentError(
        absl::StrCat("actions: expected ", base_.size(), " numbers, got ", actions.size()));
  }
  combined_.resize(actions.size());
  const float scale = static_cast<float>(config_.scale);
  for (size_t k = 0; k < actions.size(); ++k) {
    if (!std::isfinite(actions[k])) {
      return absl::InvalidArgumentError(absl::StrCat("actions[", k, "]: not finite"));
    }
    combined_[k] = std::clamp(base_[k] + scale * actions[k], -1.0f, 1.0f);
  }
  if (absl::Status s = inner_->Step(combined_, out); !s.ok()) return s;
  Augment(true, out);
  return absl::OkStatus();
}

}  // namespace auvhunt::sim

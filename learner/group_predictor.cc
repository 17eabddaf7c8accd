#include "learner/group_predictor.h"

#include <cmath>

#include "absl/strings/str_cat.h"

namespace auvhunt::learner {
namespace {

absl::Status IntInRange(const char* field, int value, int lo, int hi) {
  if (value >= lo && value <= hi) return absl::OkStatus();
  return absl::InvalidArgumentError(
      absl::StrCat(field, ": ", value, " is outside [", lo, ", ", hi, "]"));
}

absl::Status Positive(const char* field, double value, double hi) {
  if (value > 0 && value <= hi) return absl::OkStatus();
  return absl::InvalidArgumentError(absl::StrCat(field, ": ", value, " is outside (0, ", hi, "]"));
}

}  // namespace

absl::Status GroupPredictorConfig::Validate() const {
  if (kind != "ssig" && kind != "mlp") {
    return absl::InvalidArgumentError(absl::StrCat("kind: unknown \"", kind, "\" (ssig, mlp)"));
  }
  for (const absl::Status& s : {
           IntInRange("state_dim", state_dim, 1, 4096),
           IntInRange("hidden", hidden, 1, 4096),
           IntInRange("code_dim", code_dim, 1, 256),
           IntInRange("noise_dim", noise_dim, 0, 256),
           Positive("lr", lr, 1.0),
           IntInRange("batch_size", batch_size, 1, 65536),
           IntInRange("capacity", capacity, batch_size, 100000000),
           IntInRange("fit_steps", fit_steps, 0, 10000),
           Positive("fit_lr", fit_lr, 10.0),
       }) {
    if (!s.ok()) return s;
  }
  if (!(info_weight >= 0 && std::isfinite(info_weight))) {
    return absl::InvalidArgumentError(
        absl::StrCat("info_weight: ", info_weight, " must be finite and ≥ 0"));
  }
  if (!(accept_epsilon >= 0)) {
    return absl::InvalidArgumentError(
        absl::StrCat("accept_epsilon: ", accept_epsilon, " must be ≥ 0"));
  }
  return absl::OkStatus();
}

}  // namespace auvhunt::learner

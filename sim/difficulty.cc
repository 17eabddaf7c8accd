#include "sim/difficulty.h"

#include <cmath>

#include "absl/strings/str_cat.h"

namespace auvhunt::sim {

bool Difficulty::IsDefault() const {
  return hunters_required == 0 && !capture_radius_m && !max_gap_deg && gap_rule &&
         start_scale == 1.0 && evader_speed_scale == 1.0;
}

absl::Status Difficulty::Validate() const {
  if (hunters_required < 0 || hunters_required > 64) {
    return absl::InvalidArgumentError(absl::StrCat(
        "hunters_required: must be in [0, 64] (0 = every hunter), got ", hunters_required));
  }
  if (capture_radius_m &&
      !(std::isfinite(*capture_radius_m) && *capture_radius_m > 0 && *capture_radius_m <= 10000)) {
    return absl::InvalidArgumentError(
        absl::StrCat("capture_radius_m: must be in (0, 10000], got ", *capture_radius_m));
  }
  if (max_gap_deg && !(std::isfinite(*max_gap_deg) && *max_gap_deg > 0 && *max_gap_deg <= 360)) {
    return absl::InvalidArgumentError(
        absl::StrCat("max_gap_deg: must be in (0, 360], got ", *max_gap_deg));
  }
  if (!(std::isfinite(start_scale) && start_scale > 0 && start_scale <= 1)) {
    return absl::InvalidArgumentError(
        absl::StrCat("start_scale: must be in (0, 1], got ", start_scale));
  }
  if (!(std::isfinite(evader_speed_scale) && evader_speed_scale > 0 && evader_speed_scale <= 1)) {
    return absl::InvalidArgumentError(
        absl::StrCat("evader_speed_scale: must be in (0, 1], got ", evader_speed_scale));
  }
  return absl::OkStatus();
}

geometry::CaptureSpec ApplyDifficulty(const geometry::CaptureSpec& layout_rule,
                                      const Difficulty& difficulty) {
  geometry::CaptureSpec rule = layout_rule;
  if (difficulty.capture_radius_m) rule.radius_m = *difficulty.capture_radius_m;
  if (difficulty.max_gap_deg) rule.max_gap_deg = *difficulty.max_gap_deg;
  if (!difficulty.gap_rule) rule.gap_rule = false;
  if (difficulty.hunters_required > 0 && difficulty.hunters_required < 3) rule.gap_rule = false;
  return rule;
}

}  // namespace auvhunt::sim

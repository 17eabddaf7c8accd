#include "sim/current.h"

#include <algorithm>
#include <cmath>

#include "common/angles.h"

namespace auvhunt::sim {

CurrentField::CurrentField(const std::optional<geometry::CurrentSpec>& spec, double volume_min_z,
                           double volume_depth)
    : min_z_(volume_min_z), depth_(volume_depth) {
  if (!spec) return;
  speed_ = spec->speed;
  direction_ = spec->direction.normalized();
  period_ = spec->period;
  if (spec->preset == "uniform_all") {
    preset_ = CurrentPreset::kUniformAll;
  } else if (spec->preset == "shear") {
    preset_ = CurrentPreset::kShear;
  } else {
    preset_ = CurrentPreset::kPaperCurrent;
  }
}

Vec3 CurrentField::Base(double t) const {
  return speed_ * std::sin(2.0 * kPi * t / period_) * direction_;
}

Vec3 CurrentField::AtHunter(double t, double z) const {
  if (speed_ == 0.0) return Vec3::Zero();
  if (preset_ == CurrentPreset::kShear) {
    return std::clamp(1.0 - (z - min_z_) / depth_, 0.0, 1.0) * Base(t);
  }
  return Base(t);
}

Vec3 CurrentField::AtEvader(double t, double /*z*/) const {
  if (speed_ == 0.0 || preset_ != CurrentPreset::kUniformAll) return Vec3::Zero();
  return Base(t);
}

}  // namespace auvhunt::sim

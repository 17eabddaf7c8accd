// Water current (docs/model.md#currents): v_c(t) = V_c · n · sin(2π t / P),
// added to the kinematics of the vehicles it acts on.
#ifndef AUVHUNT_SIM_CURRENT_H_
#define AUVHUNT_SIM_CURRENT_H_

#include <optional>

#include "geometry/layout.h"
#include "sim/vehicle.h"

namespace auvhunt::sim {

// Which vehicles a current moves and how it varies with depth.
enum class CurrentPreset {
  kPaperCurrent,  // hunters only (the evader moves over ground)
  kUniformAll,    // hunters and evader alike
  kShear,         // hunters only, scaled by 1 − depth / volume depth
};

class CurrentField {
 public:
  // Still water.
  CurrentField() = default;
  // The layout's current; `volume_depth` (m) scales the shear preset.
  CurrentField(const std::optional<geometry::CurrentSpec>& spec, double volume_min_z,
               double volume_depth);

  // Water velocity (m/s, world frame) at time `t` (s) and depth `z` for a
  // hunter or for the evader.
  Vec3 AtHunter(double t, double z) const;
  Vec3 AtEvader(double t, double z) const;
  bool still() const { return speed_ == 0.0; }

 private:
  Vec3 Base(double t) const;

  CurrentPreset preset_ = CurrentPreset::kPaperCurrent;
  double speed_ = 0.0;
  Vec3 direction_ = Vec3::UnitX();
  double period_ = 300.0;
  double min_z_ = 0.0;
  double depth_ = 200.0;
};

}  // namespace auvhunt::sim

#endif  // AUVHUNT_SIM_CURRENT_H_

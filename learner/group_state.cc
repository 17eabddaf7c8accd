#include "learner/group_state.h"

#include <cmath>

namespace auvhunt::learner {

void EncodeGroupState(const std::vector<sim::VehicleState>& states, const GroupStateScale& scale,
                      float* out) {
  const sim::Vec3 lo = scale.volume.min, size = scale.volume.Size();
  for (size_t j = 0; j < states.size(); ++j) {
    const sim::VehicleState& s = states[j];
    float* o = out + j * kGroupNumbersPerHunter;
    for (int a = 0; a < 3; ++a) {
      o[a] = static_cast<float>(2.0 * (s.position[a] - lo[a]) / size[a] - 1.0);
    }
    o[3] = static_cast<float>(std::cos(s.heading));
    o[4] = static_cast<float>(std::sin(s.heading));
    o[5] = static_cast<float>(2.0 * s.u / scale.u_max - 1.0);
    o[6] = static_cast<float>(s.w / scale.w_max);
  }
}

sim::VehicleState DecodeHunter(const float* group, int hunter, const GroupStateScale& scale) {
  const float* o = group + hunter * kGroupNumbersPerHunter;
  const sim::Vec3 lo = scale.volume.min, size = scale.volume.Size();
  sim::VehicleState s;
  for (int a = 0; a < 3; ++a) s.position[a] = lo[a] + (o[a] + 1.0) * 0.5 * size[a];
  s.heading = std::atan2(o[4], o[3]);
  s.u = (o[5] + 1.0) * 0.5 * scale.u_max;
  s.w = o[6] * scale.w_max;
  s.r = 0.0;
  return s;
}

}  // namespace auvhunt::learner

// The hunters' group kinematic state that SSIG and the mlp predictor work
// on (docs/model.md#the-predictor-slot): per hunter (x, y, z, cos ψ, sin ψ, u,
// w), positions and speeds normalised as the observation
// (docs/model.md#observation). Torch-free.
#ifndef AUVHUNT_LEARNER_GROUP_STATE_H_
#define AUVHUNT_LEARNER_GROUP_STATE_H_

#include <vector>

#include "geometry/box.h"
#include "sim/vehicle.h"

namespace auvhunt::learner {

inline constexpr int kGroupNumbersPerHunter = 7;

// Normalisation of one episode family: its volume and speed limits.
struct GroupStateScale {
  geometry::Box volume;
  double u_max = 5.0 * 0.514444;  // m/s
  double w_max = 2.0 * 0.514444;  // m/s
};

// Writes kGroupNumbersPerHunter × states.size() numbers into `out`.
void EncodeGroupState(const std::vector<sim::VehicleState>& states, const GroupStateScale& scale,
                      float* out);

// The inverse for hunter `hunter` of an encoded group state: position,
// heading (atan2 of the sine and cosine), u and w; r is 0.
sim::VehicleState DecodeHunter(const float* group, int hunter, const GroupStateScale& scale);

}  // namespace auvhunt::learner

#endif  // AUVHUNT_LEARNER_GROUP_STATE_H_

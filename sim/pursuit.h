// Geometry shared by the geometric hunters (scripted, planner): horizontal
// helpers and the velocity that brings a hunter to its ring slot.
#ifndef AUVHUNT_SIM_PURSUIT_H_
#define AUVHUNT_SIM_PURSUIT_H_

#include <vector>

#include "sim/observation_codec.h"
#include "sim/vehicle.h"

namespace auvhunt::sim {

// Horizontal part of `v`.
inline Vec3 Flat(const Vec3& v) { return Vec3(v.x(), v.y(), 0.0); }

// z component of a × b (counter-clockwise turn from a to b when positive).
inline double CrossZ(const Vec3& a, const Vec3& b) { return a.x() * b.y() - a.y() * b.x(); }

// Largest λ ≥ 0 with |base + λ·dir| ≤ limit (dir a unit vector); 0 when base
// already exceeds the limit.
double MaxAlong(const Vec3& base, const Vec3& dir, double limit);

// Horizontal velocity (z = 0) that brings a hunter at `self` to `slot` on the
// ring around `evader`, the evader moving at `ve`, staying outside `holdoff`
// metres of the evader on the way (in the evader's frame: straight to the
// slot, or to the tangent point of the hold-off disc on the slot's side).
// It closes at gain·distance, at most as fast as `u_max` allows while also
// keeping up with the evader.
Vec3 SlotVelocity(const Vec3& self, const Vec3& evader, const Vec3& ve, const Vec3& slot,
                  double holdoff, double gain, double u_max);

// What a hunter infers from its own observation history: the evader's
// velocity from its last two positions, and the water current at the hunter
// (its displacement over the last step minus what its water-relative velocity
// accounts for, smoothed). Reset by value-initialising it each episode.
struct MotionTracker {
  bool seen = false;                      // an observation has been taken
  Vec3 last_evader = Vec3::Zero();        // the evader's position one step ago
  Vec3 evader_velocity = Vec3::Zero();    // m/s (one decision step = 1 s)
  Vec3 last_self = Vec3::Zero();          // its own position one step ago
  Vec3 last_own_velocity = Vec3::Zero();  // its own water-relative velocity then, m/s
  Vec3 drift = Vec3::Zero();              // estimated water current at the hunter, m/s

  // Takes this step's observation; `smoothing` is the newest drift sample's weight.
  void Update(const ObservationView& view, double smoothing);
};

// A team (self first, then mates) in bearing order around a ring centre.
struct RingOrder {
  std::vector<double> bearing;  // per team member, rad (atan2 around the centre)
  std::vector<int> order;       // team indices sorted by bearing
  // The turn that best fits evenly spaced slots (2π/n apart, rank r at
  // rotation + r·2π/n) to the sorted bearings (circular mean of the offsets).
  double rotation = 0.0;
};
RingOrder OrderOnRing(const std::vector<const Vec3*>& team, const Vec3& center);

}  // namespace auvhunt::sim

#endif  // AUVHUNT_SIM_PURSUIT_H_

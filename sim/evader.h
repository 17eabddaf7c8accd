// The scripted evader (docs/model.md#the-evader): heads for its goal, flees
// perceived hunters, avoids obstacles with its own sonar, slides along faces.
#ifndef AUVHUNT_SIM_EVADER_H_
#define AUVHUNT_SIM_EVADER_H_

#include <vector>

#include "geometry/world.h"
#include "sim/vehicle.h"

namespace auvhunt::sim {

struct EvaderState {
  Vec3 position = Vec3::Zero();
  Vec3 velocity = Vec3::Zero();  // over ground, m/s
};

// Behaviour constants fixed by docs/model.md#the-evader (the layout sets speed,
// perception range and flee gain).
struct EvaderParams {
  double max_flee = 5.0;        // cap on the flee vector's length
  double avoid_range_m = 30.0;  // sonar zones nearer than this push away
  double avoid_gain = 2.0;      // push of a zone at distance 0
  double slide_margin_m = 1.0;  // obstacles are inflated by this for sliding
  double max_turn_deg = 15.0;   // per step, between successive 3D velocities
  double max_vz_kn = 2.0;       // |v_z| limit
  double min_z_margin_m = 1.0;  // z kept within [vol.min.z + m, vol.max.z − m]
};

class EvaderPolicy {
 public:
  EvaderPolicy(const geometry::World* world, const EvaderParams& params = {});

  // The initial state: at the layout's start, moving towards its goal.
  EvaderState Start(const Vec3& start) const;

  // The velocity for the coming step from the hunters' positions at its
  // start (simultaneous moves). `dt` is the decision step (s); `time_s` the
  // step's start in the episode (where moving obstacles are).
  Vec3 DecideVelocity(const EvaderState& state, const std::vector<Vec3>& hunters, double dt,
                      double time_s = 0.0) const;

  // True when some hunter lies within the perception range.
  bool PerceivesAny(const Vec3& position, const std::vector<Vec3>& hunters) const;

 private:
  // Removes the velocity components that would carry the evader into an
  // inflated obstacle (where it is at `time_s`) during the next `dt` seconds.
  Vec3 Slide(const Vec3& position, Vec3 velocity, double dt, double time_s) const;

  const geometry::World* world_;
  EvaderParams params_;
  double speed_;       // m/s
  double perception_;  // m
  double flee_k_;      // m
};

}  // namespace auvhunt::sim

#endif  // AUVHUNT_SIM_EVADER_H_

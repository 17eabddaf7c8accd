// The scripted reference hunters: each steers to a slot on a ring around a
// point ahead of the evader, slots assigned in bearing order, with sonar-based
// obstacle avoidance. It reads only the observation a learner gets (delayed
// collaborators), so it is the bar the learners are measured against.
#ifndef AUVHUNT_SIM_SCRIPTED_POLICY_H_
#define AUVHUNT_SIM_SCRIPTED_POLICY_H_

#include <vector>

#include "geometry/box.h"
#include "sim/env_config.h"
#include "sim/policy.h"

namespace auvhunt::sim {

struct ScriptedPolicyConfig {
  double standoff_radius_m = 65.0;  // ring radius while the team gathers (beyond perception)
  double capture_radius_m = 15.0;   // ring radius once every hunter holds its slot
  double shrink_rate_m = 1.5;       // ring radius change per step when all are in place
  double grow_rate_m = 1.0;         // ring radius change per step while some are not
  double ready_distance_m = 15.0;   // a hunter "holds its slot" within this distance
  double lead_s = 4.0;              // aim point at least this far ahead of the evader, s
  double max_gather_s = 120.0;      // aim point at most this far ahead, s
  double aim_margin_m = 45.0;       // aim point kept this far inside the volume's x, y faces
  double gain = 0.15;               // desired velocity = v_evader + gain · (slot − p), 1/s
  double avoid_range_m = 30.0;      // sonar zones nearer than this push away
  double mate_range_m = 12.0;       // collaborators nearer than this push away
  double wall_margin_m = 20.0;      // slots are kept this far inside the volume
  double wall_lookahead_s = 6.0;    // faces push when the hunter would be near them this soon
  bool relative_bearing = false;    // the observation variant in use
};

class ScriptedPolicy : public Policy {
 public:
  // `volume` and `vehicle` decode the normalised observation.
  ScriptedPolicy(const EnvSpec& spec, const geometry::Box& volume, const VehicleParams& vehicle,
                 const ScriptedPolicyConfig& config = {});
  void Act(const BatchStep& step, std::vector<float>* actions) override;

 private:
  struct EnvMemory {
    int64_t episode = -1;
    Vec3 last_evader = Vec3::Zero();
    Vec3 evader_velocity = Vec3::Zero();
    std::vector<double> ring_radius;  // per hunter: its own view of the ring
  };
  // Decoded view of one hunter's observation.
  struct View {
    Vec3 self;
    double heading, u, w;
    std::vector<Vec3> mates;  // cyclic order i+1 … (delayed)
    Vec3 evader;
    double sonar_bearing[6], sonar_distance[6];
  };
  View Decode(const float* obs) const;
  // Fills the hunter's action and updates its ring radius.
  void ActHunter(const View& view, const Vec3& evader_velocity, double* ring_radius,
                 float* action) const;

  EnvSpec spec_;
  geometry::Box volume_;
  VehicleParams vehicle_;
  ScriptedPolicyConfig config_;
  std::vector<EnvMemory> memory_;
};

}  // namespace auvhunt::sim

#endif  // AUVHUNT_SIM_SCRIPTED_POLICY_H_

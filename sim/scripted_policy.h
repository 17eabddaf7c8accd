// The scripted reference hunters. Each hunter keeps a slot on a ring that
// translates with the evader: slots are assigned in bearing order around it
// and the ring is turned to fit where the team is. The shallower half of the
// team holds a layer above the evader and the deeper half a layer below, so
// that, gathered, the ring is beyond the evader's 3D perception range and the
// evader runs straight on. A hunter reaches its slot on an intercept course
// planned in the evader's frame, going round it outside perception. While
// one hunter lags far behind and the rest hold their slots, the ring shifts
// away from it so that the evader flees towards it. Once every hunter (as it
// last heard) holds its slot, the ring closes horizontally and vertically
// until the capture rule holds. Obstacles are avoided by steering clear of
// remembered sonar hits (plus a near-field sonar push), collaborators and the
// volume's faces push away, and the hunter's estimate of the water current is
// subtracted from its command.
// It reads only the observation a learner gets (delayed collaborators, the
// evader's current position, its own state and sonar) plus its own memory of
// earlier observations in the episode, so it is the bar the learners are
// measured against.
#ifndef AUVHUNT_SIM_SCRIPTED_POLICY_H_
#define AUVHUNT_SIM_SCRIPTED_POLICY_H_

#include <cstdint>
#include <vector>

#include "geometry/box.h"
#include "sim/env_config.h"
#include "sim/observation_view.h"
#include "sim/policy.h"
#include "sim/pursuit.h"

namespace auvhunt::sim {

struct ScriptedPolicyConfig {
  // The ring: slots at a horizontal radius around the evader, the shallower
  // half of the team a layer offset above the evader and the deeper half as
  // much below it. Gathering radius and layer keep the team beyond the
  // evader's perception (√(32² + 44²) ≈ 54 m); closed, every hunter is within
  // the capture radius (√(25² + 24²) ≈ 35 m).
  double evader_perception_m = 50.0;  // the evader's perception range (SPEC §3.3)
  double gather_radius_m = 32.0;      // horizontal ring radius while gathering
  double gather_layer_m = 44.0;       // layer offset while gathering
  double capture_radius_m = 25.0;     // horizontal ring radius when closed
  double capture_layer_m = 24.0;      // layer offset when closed
  double herd_distance_m = 30.0;      // a hunter this far off its slot gets the evader herded
  double herd_offset_m = 15.0;        // ... by moving the ring at most this far away from it
  double herd_layer_m = 32.0;         // ... and bringing the layers this near the evader
  double herd_gain = 0.5;             // offset per metre the hunter is beyond herd_distance
  double herd_rest_m = 120.0;         // ... provided every other hunter is this near its slot
  double drift_smoothing = 0.2;       // weight of the newest sample in the current estimate
  double close_rate = 0.05;           // closing progress per step while all hold their slots
  double open_rate = 0.02;            // progress given back per step while some hunter does not
  double commit_progress = 0.5;       // beyond this progress the ring no longer reopens
  double ready_distance_m = 10.0;     // a hunter "holds its slot" within this 3D distance
  double holdoff_margin_m = 3.0;      // gathering hunters stay this far beyond perception
  double gain = 0.3;                  // closing speed on the slot per metre of distance, 1/s
  double depth_gain = 0.3;            // heave towards the slot depth per metre, 1/s
  double avoid_range_m = 15.0;        // sonar zones nearer than this push away
  double clear_lookahead_m = 25.0;    // the run ahead kept clear of remembered obstacles
  double clearance_m = 6.0;           // ... by this much
  int max_obstacle_hits = 400;        // remembered sonar hits per hunter (oldest dropped)
  double mate_range_m = 12.0;         // collaborators nearer than this push away
  double wall_margin_m = 20.0;        // slots are kept this far inside the volume's x, y faces
  double depth_margin_m = 5.0;        // ... and this far inside its z faces
  double wall_lookahead_s = 6.0;      // faces push when the hunter would be near them this soon
  bool relative_bearing = false;      // the observation variant in use
};

class ScriptedPolicy : public Policy {
 public:
  // `volume` and `vehicle` decode the normalised observation.
  ScriptedPolicy(const EnvSpec& spec, const geometry::Box& volume, const VehicleParams& vehicle,
                 const ScriptedPolicyConfig& config = {});
  void Act(const BatchStep& step, std::vector<float>* actions) override;

 private:
  // What one hunter remembers from its own earlier observations.
  struct HunterMemory {
    MotionTracker motion;             // the evader's velocity and the current, from its own history
    double progress = 0.0;            // this hunter's view of how far the ring has closed, [0, 1]
    std::vector<Vec3> obstacle_hits;  // where its sonar has hit obstacles (z unused)
    int detour_side = 0;              // +1 / −1: the side it last turned to round an obstacle
  };
  // Decoded view of one hunter's observation.
  using View = ObservationView;
  // Fills the hunter's action and updates its memory.
  void ActHunter(const View& view, HunterMemory* memory, float* action) const;
  // `desired` plus pushes away from sonar hits, near collaborators and the
  // volume's faces.
  Vec3 AddSafety(const View& view, Vec3 desired) const;
  // Adds this step's sonar hits to the hunter's obstacle memory.
  void RememberObstacles(const View& view, HunterMemory* memory) const;
  // `desired` turned by the least angle (in the horizontal plane) for which
  // the straight run ahead keeps clear of every remembered obstacle hit.
  Vec3 SteerClear(const View& view, HunterMemory* memory, const Vec3& desired) const;

  EnvSpec spec_;
  geometry::Box volume_;
  VehicleParams vehicle_;
  ScriptedPolicyConfig config_;
  ObservationDecoder decoder_;
  std::vector<int64_t> episode_;      // per env: the episode its memory belongs to
  std::vector<HunterMemory> memory_;  // [env][hunter]
};

}  // namespace auvhunt::sim

#endif  // AUVHUNT_SIM_SCRIPTED_POLICY_H_

// The encirclement ring shared by the geometric hunters (ScriptedPolicy,
// planning::PlannerPolicy). Each hunter reads the team from its own
// observation (itself and its collaborators as last heard of) and puts the
// slots on a ring round the evader in bearing order, the ring turned to fit
// where the team is; the shallower half of the team holds a layer above the
// evader and the deeper half a layer below. Gathered beyond the evader's
// perception, the ring closes while every hunter holds its slot and opens
// again while one does not, until the team is committed to the capture. On
// top of what a policy wants, sonar hits, near collaborators and the volume's
// faces push the hunter away, and the command becomes a (Δu, Δw, Δψ) action,
// slower while turning.
// Each policy passes its own RingPursuitConfig; the defaults are the
// scripted hunters' values. Stateless and thread-safe: a hunter's progress
// lives in the policy's memory.
#ifndef AUVHUNT_SIM_RING_PURSUIT_H_
#define AUVHUNT_SIM_RING_PURSUIT_H_

#include <vector>

#include "geometry/box.h"
#include "geometry/sonar.h"
#include "sim/env_config.h"
#include "sim/observation_codec.h"
#include "sim/pursuit.h"
#include "sim/vehicle.h"

namespace auvhunt::sim {

struct RingPursuitConfig {
  // The ring: slots at a horizontal radius round the evader, the layers this
  // far above and below it. Gathering radius and layer keep the team beyond
  // the evader's perception (√(32² + 44²) ≈ 54 m); closed, every hunter is
  // within the capture radius (√(25² + 24²) ≈ 35 m).
  double evader_perception_m = 50.0;  // the evader's perception range (docs/model.md#the-evader)
  double holdoff_margin_m = 3.0;      // gathering hunters stay this far beyond perception
  double gather_radius_m = 32.0;      // horizontal ring radius while gathering
  double gather_layer_m = 44.0;       // layer offset while gathering
  double capture_radius_m = 25.0;     // horizontal ring radius when closed
  double capture_layer_m = 24.0;      // layer offset when closed
  double slot_wall_margin_m = 20.0;   // slots are kept this far inside the x, y faces
  double slot_depth_margin_m = 5.0;   // ... and the z faces
  // Progress hysteresis, progress in [0, 1] (0 = gathering, 1 = closed).
  double close_rate = 0.05;        // closing progress per step while all hold their slots
  double open_rate = 0.02;         // progress given back per step while some hunter does not
  double commit_progress = 0.5;    // beyond this progress the ring no longer reopens
  double ready_distance_m = 10.0;  // a hunter "holds its slot" within this 3D distance
  // Tracking a slot.
  double gain = 0.3;        // closing speed on the slot per metre of distance, 1/s
  double depth_gain = 0.3;  // heave towards the slot depth per metre, 1/s
  // Safety pushes, in units of the vehicle's top speed.
  double avoid_range_m = 15.0;       // sonar zones that saw an obstacle nearer than this push away
  double sidestep_gain = 1.5;        // ... and sideways, away from the hit's side (0 = not)
  double mate_range_m = 12.0;        // collaborators nearer than this push away
  double face_margin_m = 20.0;       // the x, y faces push when the hunter would be this near ...
  double face_depth_margin_m = 5.0;  // ... the z faces when this near ...
  double face_lookahead_s = 6.0;     // ... this soon at its present velocity
  // Turning: speed factor while the command points more than 90° off the
  // heading, and whether the speed also eases, as 0.5 + 0.5·cos(|Δψ| − 30°),
  // between 30° and 90°.
  double reverse_speed_factor = 0.5;
  bool ease_turns = false;
  // Closing, as the v2 hunters do it (WithV2Closing; the defaults here, off,
  // are the original ring). The evader flees the centroid of the hunters it
  // perceives at full strength once that centroid is within 10 m of it
  // (docs/model.md#the-evader), so a closing team can steer it.
  // Beyond the commit progress the ring goes on closing while a hunter is
  // off its slot (false: it waits for every hunter to hold its slot again).
  bool close_when_committed = false;
  // While the ring closes its centre sits this far from the evader towards
  // the volume's nearest faces (horizontally), so that the evader heads
  // inwards; 0 = centred on the evader.
  double steer_offset_m = 0.0;
  // Committed, a hunter that lags in depth behind its layer comes in
  // horizontally instead, so that it would be at most closing_reach_m from
  // the evader (never nearer than min_closing_radius_m horizontally); 0 = off.
  double closing_reach_m = 0.0;
  double min_closing_radius_m = 12.0;
  // Committed, a hunter holds its layer no nearer to the evader's depth than
  // the other layer's mean offset less layer_slack_m (the team's centroid
  // stays near the evader's depth, so it does not flee up or down faster than
  // the lagging layer can follow).
  bool balance_layers = false;
  double layer_slack_m = 6.0;
  // Hunter i holds its layer (i − 2.5)·layer_stagger_m farther from the
  // evader's depth, so that two hunters crossing on the ring pass at
  // different depths.
  double layer_stagger_m = 0.0;
};

// `base` with the v2 ring: closing as soon as every hunter is within 60 m of
// its slot and then not stopping, the evader steered inwards by 6 m, depth
// laggards closing in horizontally to 38 m, balanced layers, layers staggered
// by 1.2 m per hunter.
RingPursuitConfig WithV2Closing(RingPursuitConfig base);

// One hunter's view of the team on the ring this step. `team` points into
// the ObservationView it was made from, which must outlive it.
struct RingTeam {
  std::vector<const Vec3*> team;  // self first, then mates as last heard of
  RingOrder ring;                 // the team in bearing order round the evader
  double split = 0.0;             // z of the shallowest of the deeper half
  double my_layer = 1.0;          // this hunter's layer: −1 above the evader, +1 below (z down)
  int my_rank = 0;                // this hunter's rank in bearing order
};

// How far the team is off its slots (ring centred on the evader).
struct OffSlots {
  double worst = 0.0;   // m, the laggard's 3D distance to its slot
  double second = 0.0;  // m, the next worst
  int laggard = 0;      // the laggard's rank
};

class RingPursuit {
 public:
  // From the environment's spec: its volume bounds the slots and pushes,
  // its vehicle gives the speed limits, its sonar is the fan the
  // observations come from (its range means nothing seen).
  RingPursuit(const RingPursuitConfig& config, const EnvSpec& spec);

  const RingPursuitConfig& config() const { return config_; }

  // The team of `view` on the ring round the evader (at least one hunter).
  RingTeam Arrange(const ObservationView& view) const;

  // The slot of `rank` round `centre` on layer `side` (−1 above the centre,
  // +1 below) with the ring closed by `progress`; `gather_layer` is the
  // layer offset at progress 0 (config().gather_layer_m unless the policy
  // moves it). Kept inside the volume by the slot margins.
  Vec3 Slot(const RingTeam& team, const Vec3& centre, int rank, double side, double progress,
            double gather_layer) const;

  // Every member's distance to its slot round `evader` at `progress`, on the
  // layer its depth puts it in.
  OffSlots MeasureOffSlots(const RingTeam& team, const Vec3& evader, double progress) const;

  // `progress` one step on: closing while `worst` < ready distance, else
  // opening unless beyond the commit progress (closing on there with
  // close_when_committed); in [0, 1].
  double StepProgress(double progress, double worst) const;

  // The ring's centre at `progress`: the evader, moved by steer_offset_m
  // while the ring closes.
  Vec3 Centre(const Vec3& evader, double progress) const;

  // `slot` (of hunter `hunter` of `view`'s team, round `centre`) with the
  // layer balance, the stagger and the depth laggard's horizontal closing
  // the config asks for, kept inside the volume.
  Vec3 ShapeSlot(const ObservationView& view, const RingTeam& team, int hunter, const Vec3& centre,
                 double progress, Vec3 slot) const;

  // The hold-off radius round the evader for a hunter heading for `slot`:
  // while the ring is open (progress 0) and the hunter is off its slot, the
  // horizontal radius at its depth offset that keeps it beyond perception
  // plus margin; 0 otherwise.
  double Holdoff(const ObservationView& view, double progress, const Vec3& slot) const;

  // The velocity that takes the hunter to `slot` (SlotVelocity in the
  // horizontal plane, the evader's heave plus depth_gain · depth error).
  Vec3 TrackSlot(const ObservationView& view, const Vec3& evader_velocity, const Vec3& slot,
                 double holdoff) const;

  // True when sonar zone `zone` of `view` saw an obstacle: a reading under
  // the sonar's range less 0.5 m.
  bool SonarHit(const ObservationView& view, int zone) const;

  // `desired` plus the pushes away from sonar hits, near collaborators and
  // the volume's faces.
  Vec3 AddPushes(const ObservationView& view, Vec3 desired) const;

  // The action (Δu, Δw, Δψ in [−1, 1]) that steers `view`'s hunter along the
  // water-relative velocity `desired`, slowed while turning.
  void ToAction(const ObservationView& view, const Vec3& desired, float* action) const;

 private:
  RingPursuitConfig config_;
  geometry::Box volume_;
  VehicleParams vehicle_;
  geometry::SonarConfig sonar_;
};

}  // namespace auvhunt::sim

#endif  // AUVHUNT_SIM_RING_PURSUIT_H_

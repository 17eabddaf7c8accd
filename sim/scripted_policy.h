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
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "geometry/box.h"
#include "geometry/layout.h"
#include "geometry/sonar.h"
#include "sim/env_config.h"
#include "sim/observation_codec.h"
#include "sim/policy.h"
#include "sim/pursuit.h"
#include "sim/ring_pursuit.h"

namespace auvhunt::sim {

struct ScriptedPolicyConfig {
  // The ring (slots, layers, closing), the safety pushes and the turn
  // slowdown; RingPursuitConfig's defaults are the scripted hunters' values.
  RingPursuitConfig pursuit;
  // Herding: while one hunter lags far behind and the rest hold their slots,
  // the ring moves away from it.
  double herd_distance_m = 30.0;  // a hunter this far off its slot gets the evader herded
  double herd_offset_m = 15.0;    // ... by moving the ring at most this far away from it
  double herd_layer_m = 32.0;     // ... and bringing the layers this near the evader
  double herd_gain = 0.5;         // offset per metre the hunter is beyond herd_distance
  double herd_rest_m = 120.0;     // ... provided every other hunter is this near its slot
  double drift_smoothing = 0.2;   // weight of the newest sample in the current estimate
  // Remembered sonar hits: the run ahead is kept clear of them.
  double clear_lookahead_m = 25.0;  // the run ahead kept clear of remembered obstacles
  double clearance_m = 6.0;         // ... by this much
  int max_obstacle_hits =
      400;  // remembered sonar hits per hunter (oldest dropped; 0 = this step's only)
  // Memory ablations. forget_motion: each step the hunter forgets the
  // evader's velocity, the current and its detour side (they stay 0).
  // fit_progress: the ring's progress is, before being stepped as usual, the
  // one whose slots the team (as last heard of) fits best now (0.05 grid).
  // Both, with max_obstacle_hits = 0: the action depends on the observation
  // alone.
  bool forget_motion = false;
  bool fit_progress = false;
  // Steer clear of remembered obstacles before adding the safety pushes
  // (false: after them, where a push away from a face and the pull to a slot
  // behind it can cancel and hold the hunter still against the face).
  bool steer_before_pushes = false;
};

// The named scripted variants (an earlier name, sim/policy_names.h, is read
// as the name it maps to): "scripted-v1" (the defaults above; earlier
// "scripted");
// "scripted-v2", which closes the ring as soon as every hunter is within 60 m
// of its slot (ready_distance_m) and then does not stop, steers the evader
// inwards, balances and staggers its layers, closes in horizontally when it
// lags in depth (pursuit = WithV2Closing(defaults)), and rounds remembered
// obstacles before the pushes (steer_before_pushes; docs/simulation.md);
// "scripted-v2-without-PART", scripted-v2 with one part set back to the
// "scripted-v1" value, PART one of early-close, keep-closing, steer,
// depth-lag, balance, stagger, steer-first (ablations);
// "scripted-fit", whose closed ring is scaled down (never up) so that a
// hunter on its slot sits within 85 % of the layout's capture radius (the
// default ring's slots are √(25² + 24²) ≈ 35 m from the evader: enough for
// the 40 m rule, not for a 20 m one); and the memory ablations
// "scripted-reactive" (only this step's sonar hits, max_obstacle_hits = 0), "scripted-nomotion"
// (reactive + forget_motion), "scripted-noprogress" (reactive + fit_progress) and
// "scripted-memoryless" (all three). INVALID_ARGUMENT naming --policy for another name.
absl::StatusOr<ScriptedPolicyConfig> ScriptedVariant(const std::string& name,
                                                     const geometry::CaptureSpec& capture);
// True for the names ScriptedVariant accepts (the earlier names too).
bool IsScriptedVariant(const std::string& name);

// A named variant and what it is, in a few words.
struct ScriptedVariantInfo {
  std::string name;
  std::string summary;
};
// Every name ScriptedVariant accepts but the earlier ones, in the order help
// texts list them (scripted-v2, scripted-v1, each scripted-v2-without-PART,
// scripted-fit, the memory ablations).
std::vector<ScriptedVariantInfo> ScriptedVariants();

class ScriptedPolicy : public Policy {
 public:
  // For episodes of `spec`: its codec decodes the observation, its volume
  // bounds the ring's slots and the pushes.
  explicit ScriptedPolicy(const EnvSpec& spec, const ScriptedPolicyConfig& config = {});
  void Act(const BatchStep& step, std::vector<float>* actions) override;
  // How far hunter `hunter` of env `env` believes the ring has closed, [0, 1],
  // after its last Act (0 before any).
  double progress(int env, int hunter) const;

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
  // `hunter` is the hunter's index in its team.
  void ActHunter(const View& view, int hunter, HunterMemory* memory, float* action) const;
  // Adds this step's sonar hits to the hunter's obstacle memory.
  void RememberObstacles(const View& view, HunterMemory* memory) const;
  // `desired` turned by the least angle (in the horizontal plane) for which
  // the straight run ahead keeps clear of every remembered obstacle hit.
  Vec3 SteerClear(const View& view, HunterMemory* memory, const Vec3& desired) const;

  EnvSpec spec_;
  ScriptedPolicyConfig config_;
  ObservationCodec codec_;
  RingPursuit pursuit_;
  std::vector<int64_t> episode_;      // per env: the episode its memory belongs to
  std::vector<HunterMemory> memory_;  // [env][hunter]
};

}  // namespace auvhunt::sim

#endif  // AUVHUNT_SIM_SCRIPTED_POLICY_H_

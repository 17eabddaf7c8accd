// Configuration of hunting episodes and the environment spec that learners,
// planners and the world service size themselves from (docs/model.md).
#ifndef AUVHUNT_SIM_ENV_CONFIG_H_
#define AUVHUNT_SIM_ENV_CONFIG_H_

#include <string>
#include <vector>

#include "absl/status/status.h"
#include "geometry/box.h"
#include "geometry/sonar.h"
#include "sim/delay.h"
#include "sim/vehicle.h"

namespace auvhunt::sim {

// Reward presets (docs/model.md#rewards).
enum class RewardPreset {
  kPaper,   // the paper's terms as written
  kShaped,  // potential shaping, positive per-step terms ×0.1, holding only < 10 m
  // As kShaped, but the shaping term is Φ(s′) − Φ(s) (undiscounted): with γ < 1
  // `shaped`'s γΦ(s′) − Φ(s) pays (1 − γ)·d/100 per step for merely being far,
  // and SAC was measured to learn to sit still for it (RESULTS.md).
  kProgress,
  // As kProgress (undiscounted shaping) with the hunting −1 scaled by 0.1 like
  // the positive per-step terms, and Φ set to 0 only at capture: at the other
  // terminals Φ keeps its last value, so an escape or a collision pays no
  // shaping bonus (a terminal reward, not policy-invariant shaping;
  // docs/model.md#rewards). EpisodeConfig::team_potential adds the team capture
  // margin to Φ.
  kTeam,
};

// Names of the logged reward terms, in the order of StepResult::reward_terms.
inline constexpr int kNumRewardTerms = 6;
const char* RewardTermName(int term);  // safe, encircle, holding, hunting, finish, shaping

// Per-episode settings. Plain data with the spec's defaults; Validate()
// before use.
struct EpisodeConfig {
  DelayConfig delay;                           // L = 2, P_c = 1, warm-up with true states
  RewardPreset reward = RewardPreset::kPaper;  // reward preset
  double gamma = 0.99;                         // discount used by the shaping term, (0, 1]
  bool jitter = false;                         // start jitter (docs/model.md#evaluation-protocols)
  bool relative_bearing = false;               // observation variant: ϕ − ψ instead of ϕ
  // Observation variant (docs/model.md#observation): two more numbers per
  // hunter, the evader's horizontal velocity in the hunter's frame from its own
  // two newest observations (0 on the first step), divided by the evader's
  // speed.
  bool evader_velocity = false;
  // Observation variant (docs/model.md#observation): one more number per
  // hunter, last, the ring's closing progress in [0, 1] as the scripted
  // hunters' filter holds it after this observation (RingProgressFilter): what
  // they remember of how far the ring has closed, made observable.
  bool ring_progress = false;
  // Observation variant (docs/model.md#observation): three more numbers per
  // hunter, last, the ring around the evader as the hunter sees it (its own
  // position, its collaborators' as in the observation, the evader's
  // horizontal bearings around the evader): the angle to the nearest
  // collaborator counter-clockwise, clockwise, and the ring's largest gap,
  // each as angle/π − 1. Where the hunter stands in the ring, made observable.
  bool ring_gaps = false;
  // Reward `team` only: Φ_i = −d_i/100 + Φ_team with Φ_team = −[max(0, max_j d_j − R)
  // + R·max(0, gap − G)/G]/100 (R capture radius, G max gap; the gap term is 0
  // without the layout's gap rule), docs/model.md#rewards.
  bool team_potential = false;
  int max_steps = 0;      // 0 = the layout's max_steps
  double dt = 1.0;        // decision step, s
  VehicleParams vehicle;  // hunter dynamics
  // INVALID_ARGUMENT naming the field when out of range.
  absl::Status Validate() const;
};

// Parses "paper" / "shaped" / "progress" / "team".
absl::Status ParseRewardPreset(const std::string& name, RewardPreset* preset);
const char* RewardPresetName(RewardPreset preset);

// One named number of a vector, with its bounds.
struct FieldSpec {
  std::string name;
  float low;
  float high;
};

// An environment described by itself (EnvPool-style spec): the shapes and
// meaning of what it exchanges and the resolved configuration of its
// episodes. Observations are [num_hunters][observation_size()], actions
// [num_hunters][3] in [−1, 1], global state [global_state_size()]. Every
// consumer (codec, predictors, policies, checkpoints, the wire) reads what it
// needs from here; sim/env_spec_json.h is its one JSON mapping.
struct EnvSpec {
  int num_hunters = 0;
  std::vector<FieldSpec> observation;  // per hunter
  std::vector<FieldSpec> action;       // per hunter: du, dw, dpsi
  std::vector<FieldSpec> global_state;
  int max_steps = 0;  // the resolved step limit (episode.max_steps is the same)
  // The episodes' configuration, resolved: max_steps filled from the layout,
  // vehicle limits with their defaults (HunterDynamics::params()).
  EpisodeConfig episode;
  geometry::Box volume;         // the layout's volume: the observation's position scale
  geometry::SonarConfig sonar;  // the fan: the observation's sonar scales
  int observation_size() const { return static_cast<int>(observation.size()); }
  int action_size() const { return static_cast<int>(action.size()); }
  int global_state_size() const { return static_cast<int>(global_state.size()); }
};

// The spec of episodes with `num_hunters` hunters under the resolved
// `episode` (max_steps > 0) in `volume`, sensing with `sonar`.
EnvSpec MakeEnvSpec(int num_hunters, const EpisodeConfig& episode, const geometry::Box& volume,
                    const geometry::SonarConfig& sonar);

}  // namespace auvhunt::sim

#endif  // AUVHUNT_SIM_ENV_CONFIG_H_

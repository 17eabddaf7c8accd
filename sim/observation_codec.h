// The observation layout of docs/model.md#observation, in one place: the only
// code that knows where each number of a hunter's observation or of the global
// state sits and how it is scaled. It encodes (the episode), decodes (the
// geometric hunters), and rewrites a hunter's view of its collaborators (the
// predictor slot), all from the environment's spec (volume, vehicle limits,
// observation variant, sonar fan). Stateless and thread-safe.
#ifndef AUVHUNT_SIM_OBSERVATION_CODEC_H_
#define AUVHUNT_SIM_OBSERVATION_CODEC_H_

#include <vector>

#include "geometry/sonar.h"
#include "sim/env_config.h"
#include "sim/vehicle.h"

namespace auvhunt::sim {

// A hunter's observation in world units. It holds only what the observation
// holds: collaborators as last heard of.
struct ObservationView {
  Vec3 self = Vec3::Zero();  // m
  double heading = 0.0;      // rad
  double u = 0.0, w = 0.0;   // m/s
  double r = 0.0;            // rad/s
  std::vector<Vec3> mates;   // cyclic order i+1 … (positions as last heard of)
  Vec3 evader = Vec3::Zero();
  double sonar_bearing[geometry::kSonarZones];   // rad, relative
  double sonar_distance[geometry::kSonarZones];  // m (range when nothing is seen)
};

class ObservationCodec {
 public:
  // Takes what it needs of `spec` (num_hunters, volume, episode.vehicle,
  // episode.relative_bearing, sonar); `spec` need not outlive it.
  explicit ObservationCodec(const EnvSpec& spec);

  // Writes one hunter's spec.observation_size() numbers: its own state, the
  // collaborators' positions `mates` (H − 1, cyclic order, as last heard
  // of), the evader's position, their centroid and the sonar zones.
  // With the evader_velocity variant, `evader_velocity` (world frame, already
  // divided by the evader's speed) is written in the hunter's frame; with the
  // ring_progress variant, `ring_progress` ([0, 1]) after it; with the
  // ring_gaps variant its three numbers, last.
  void Encode(const VehicleState& self, const Vec3* mates, const Vec3& evader,
              const geometry::SonarReading& sonar, float* obs,
              const Vec3& evader_velocity = Vec3::Zero(), double ring_progress = 0.0) const;

  // Rewrites the collaborator slots and the centroid of one hunter's
  // observation `obs` for a hunter at `self` that believes its collaborators
  // are at `mates` (H − 1, cyclic order), and with the ring_gaps variant its
  // ring gaps (around the evader `obs` holds); the rest is left as it is.
  void WriteMates(const VehicleState& self, const Vec3* mates, float* obs) const;

  // Decodes one hunter's observation back to world units.
  ObservationView Decode(const float* obs) const;

  // The global true state (docs/model.md#observation): every hunter's (x, y, z,
  // ψ, u, w, r), the evader's position and velocity, t / max_steps.
  void EncodeGlobalState(const std::vector<VehicleState>& hunters, const Vec3& evader,
                         const Vec3& evader_velocity, double t_fraction, float* global) const;
  // Hunter `hunter`'s state as the global state `global` holds it.
  VehicleState HunterFromGlobal(const float* global, int hunter) const;

  // Numbers of CentralState: 8 per hunter, 7 for the evader and the clock.
  int central_state_size() const { return 8 * num_hunters_ + 7; }
  // The global state normalised for a centralised critic
  // (docs/model.md#observation) as hunter `first` sees it: the hunters' blocks
  // in cyclic order first, first + 1, … (mod H), each (x, y, z) scaled as the
  // observation, cos ψ, sin ψ, u and w and r by their limits as the
  // observation; then the evader's position (as the hunters'), its velocity
  // divided by the hunters' u_max, and t / max_steps. Writes
  // central_state_size() numbers.
  void CentralState(const float* global, int first, float* out) const;

 private:
  // Writes (ϕ, d_p, d_z) of `target` seen from `self` at obs[0..2].
  void WriteRelative(const VehicleState& self, const Vec3& target, float* obs) const;
  // The position whose (ϕ, d_p, d_z) from `self` are obs[0..2].
  Vec3 ReadRelative(const Vec3& self, double heading, const float* obs) const;
  // The ring_gaps variant's three numbers for a hunter at `self` with
  // collaborators `mates`, around the evader that `obs` holds.
  void WriteRingGaps(const VehicleState& self, const Vec3* mates, float* obs) const;

  int num_hunters_;
  geometry::Box volume_;
  VehicleParams vehicle_;
  bool relative_bearing_;
  bool evader_velocity_;
  bool ring_progress_;
  bool ring_gaps_;
  geometry::SonarConfig sonar_;
};

}  // namespace auvhunt::sim

#endif  // AUVHUNT_SIM_OBSERVATION_CODEC_H_

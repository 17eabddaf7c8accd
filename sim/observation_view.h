// A hunter's observation decoded back to world units: the inverse of the
// normalisation in Episode::WriteObservation (SPEC §4.1), for policies that
// reason geometrically (scripted, planner). It holds only what the
// observation holds: collaborators as last heard of.
#ifndef AUVHUNT_SIM_OBSERVATION_VIEW_H_
#define AUVHUNT_SIM_OBSERVATION_VIEW_H_

#include <vector>

#include "geometry/box.h"
#include "geometry/sonar.h"
#include "sim/env_config.h"
#include "sim/vehicle.h"

namespace auvhunt::sim {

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

class ObservationDecoder {
 public:
  // `volume` and `vehicle` are those of the episodes; `relative_bearing`
  // the observation variant in use; `sonar` the fan's configuration.
  ObservationDecoder(const EnvSpec& spec, const geometry::Box& volume, const VehicleParams& vehicle,
                     bool relative_bearing, const geometry::SonarConfig& sonar = {});

  // Decodes one hunter's spec.observation_size() numbers.
  ObservationView Decode(const float* obs) const;

 private:
  int num_hunters_;
  geometry::Box volume_;
  VehicleParams vehicle_;
  bool relative_bearing_;
  geometry::SonarConfig sonar_;
};

}  // namespace auvhunt::sim

#endif  // AUVHUNT_SIM_OBSERVATION_VIEW_H_

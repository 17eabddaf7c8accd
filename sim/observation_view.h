// A hunter's observation decoded back to world units, for policies that
// reason geometrically (scripted, planner): ObservationCodec::Decode with
// the scales given one by one.
#ifndef AUVHUNT_SIM_OBSERVATION_VIEW_H_
#define AUVHUNT_SIM_OBSERVATION_VIEW_H_

#include "geometry/box.h"
#include "geometry/sonar.h"
#include "sim/env_config.h"
#include "sim/observation_codec.h"
#include "sim/vehicle.h"

namespace auvhunt::sim {

class ObservationDecoder {
 public:
  // `volume` and `vehicle` are those of the episodes; `relative_bearing`
  // the observation variant in use; `sonar` the fan's configuration.
  ObservationDecoder(const EnvSpec& spec, const geometry::Box& volume, const VehicleParams& vehicle,
                     bool relative_bearing, const geometry::SonarConfig& sonar = {});

  // Decodes one hunter's spec.observation_size() numbers.
  ObservationView Decode(const float* obs) const { return codec_.Decode(obs); }

 private:
  ObservationCodec codec_;
};

}  // namespace auvhunt::sim

#endif  // AUVHUNT_SIM_OBSERVATION_VIEW_H_

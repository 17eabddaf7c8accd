#include "sim/observation_view.h"

namespace auvhunt::sim {
namespace {

EnvSpec WithScales(EnvSpec spec, const geometry::Box& volume, const VehicleParams& vehicle,
                   bool relative_bearing, const geometry::SonarConfig& sonar) {
  spec.volume = volume;
  spec.episode.vehicle = vehicle;
  spec.episode.relative_bearing = relative_bearing;
  spec.sonar = sonar;
  return spec;
}

}  // namespace

ObservationDecoder::ObservationDecoder(const EnvSpec& spec, const geometry::Box& volume,
                                       const VehicleParams& vehicle, bool relative_bearing,
                                       const geometry::SonarConfig& sonar)
    : codec_(WithScales(spec, volume, vehicle, relative_bearing, sonar)) {}

}  // namespace auvhunt::sim

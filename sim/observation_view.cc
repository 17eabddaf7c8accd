#include "sim/observation_view.h"

#include <algorithm>
#include <cmath>

#include "common/angles.h"

namespace auvhunt::sim {

ObservationDecoder::ObservationDecoder(const EnvSpec& spec, const geometry::Box& volume,
                                       const VehicleParams& vehicle, bool relative_bearing,
                                       const geometry::SonarConfig& sonar)
    : num_hunters_(spec.num_hunters),
      volume_(volume),
      vehicle_(vehicle),
      relative_bearing_(relative_bearing),
      sonar_(sonar) {}

ObservationView ObservationDecoder::Decode(const float* o) const {
  const Vec3 size = volume_.Size();
  const double lh = std::max(size.x(), size.y());
  const double lz = size.z();
  ObservationView v;
  for (int a = 0; a < 3; ++a) v.self[a] = volume_.min[a] + (o[a] + 1.0) * 0.5 * size[a];
  v.heading = o[3] * kPi;
  v.u = (o[4] + 1.0) * 0.5 * vehicle_.u_max;
  v.w = o[5] * vehicle_.w_max;
  v.r = o[6] * DegToRad(15.0);
  int n = 7;
  auto target = [&]() {
    double phi = o[n] * kPi;
    if (relative_bearing_) phi += v.heading;
    const double dp = o[n + 1] * lh, dz = o[n + 2] * lz;
    n += 3;
    return Vec3(v.self.x() + dp * std::cos(phi), v.self.y() + dp * std::sin(phi), v.self.z() + dz);
  };
  v.mates.reserve(num_hunters_ - 1);
  for (int k = 1; k < num_hunters_; ++k) v.mates.push_back(target());
  v.evader = target();
  n += 3;  // the centroid follows from self and mates
  const double half_fov = DegToRad(sonar_.half_fov_deg);
  for (int z = 0; z < geometry::kSonarZones; ++z) {
    v.sonar_bearing[z] = o[n] * half_fov;
    v.sonar_distance[z] = o[n + 1] * sonar_.range_m;
    n += 2;
  }
  return v;
}

}  // namespace auvhunt::sim

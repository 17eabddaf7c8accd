#include "sim/observation_codec.h"

#include <algorithm>
#include <cmath>

#include "absl/container/inlined_vector.h"
#include "common/angles.h"
#include "sim/rules.h"

namespace auvhunt::sim {
namespace {

// Offsets of docs/model.md#observation (H hunters): own state, H − 1
// collaborators, the evader, the centroid (3 numbers each), then the sonar
// zones (2 each).
constexpr int kOwnState = 7;
constexpr int kTarget = 3;
constexpr int kHunterState = 7;         // per hunter in the global state
constexpr double kYawRateScale = 15.0;  // deg/s

int MateOffset(int slot) { return kOwnState + kTarget * (slot - 1); }  // slot 1 … H − 1
int EvaderOffset(int h) { return kOwnState + kTarget * (h - 1); }
int CentroidOffset(int h) { return EvaderOffset(h) + kTarget; }
int SonarOffset(int h) { return CentroidOffset(h) + kTarget; }

// Counter-clockwise angle from bearing a to bearing b, in [0, 2π).
double AngleFromTo(double a, double b) {
  const double d = std::fmod(b - a, 2 * kPi);
  return d < 0 ? d + 2 * kPi : d;
}

}  // namespace

ObservationCodec::ObservationCodec(const EnvSpec& spec)
    : num_hunters_(spec.num_hunters),
      volume_(spec.volume),
      vehicle_(spec.episode.vehicle),
      relative_bearing_(spec.episode.relative_bearing),
      evader_velocity_(spec.episode.evader_velocity),
      ring_progress_(spec.episode.ring_progress),
      ring_gaps_(spec.episode.ring_gaps),
      sonar_(spec.sonar) {}

void ObservationCodec::WriteRelative(const VehicleState& self, const Vec3& target, float* o) const {
  const Vec3 size = volume_.Size();
  const double horizontal_scale = std::max(size.x(), size.y());
  const double vertical_scale = size.z();
  const Vec3 d = target - self.position;
  double phi = std::atan2(d.y(), d.x());
  if (relative_bearing_) phi = WrapAngle(phi - self.heading);
  o[0] = static_cast<float>(phi / kPi);
  o[1] = static_cast<float>(std::hypot(d.x(), d.y()) / horizontal_scale);
  o[2] = static_cast<float>(d.z() / vertical_scale);
}

void ObservationCodec::Encode(const VehicleState& s, const Vec3* mates, const Vec3& evader,
                              const geometry::SonarReading& sonar, float* o,
                              const Vec3& evader_velocity, double ring_progress) const {
  const Vec3 size = volume_.Size();
  for (int a = 0; a < 3; ++a) {
    o[a] = static_cast<float>(2.0 * (s.position[a] - volume_.min[a]) / size[a] - 1.0);
  }
  o[3] = static_cast<float>(WrapAngle(s.heading) / kPi);
  o[4] = static_cast<float>(2.0 * s.u / vehicle_.u_max - 1.0);
  o[5] = static_cast<float>(s.w / vehicle_.w_max);
  o[6] = static_cast<float>(s.r / DegToRad(kYawRateScale));
  WriteRelative(s, evader, o + EvaderOffset(num_hunters_));
  WriteMates(s, mates, o);
  const double half_fov = DegToRad(sonar_.half_fov_deg);
  float* z = o + SonarOffset(num_hunters_);
  for (const auto& zone : sonar.zones) {
    *z++ = static_cast<float>(zone.bearing / half_fov);
    *z++ = static_cast<float>(zone.distance / sonar_.range_m);
  }
  if (evader_velocity_) {
    const double c = std::cos(s.heading), sn = std::sin(s.heading);
    *z++ = static_cast<float>(c * evader_velocity.x() + sn * evader_velocity.y());
    *z++ = static_cast<float>(-sn * evader_velocity.x() + c * evader_velocity.y());
  }
  if (ring_progress_) *z++ = static_cast<float>(ring_progress);
}

void ObservationCodec::WriteMates(const VehicleState& self, const Vec3* mates, float* o) const {
  Vec3 centroid = self.position;
  for (int slot = 1; slot < num_hunters_; ++slot) {
    WriteRelative(self, mates[slot - 1], o + MateOffset(slot));
    centroid += mates[slot - 1];
  }
  WriteRelative(self, centroid / num_hunters_, o + CentroidOffset(num_hunters_));
  if (ring_gaps_) WriteRingGaps(self, mates, o);
}

Vec3 ObservationCodec::ReadRelative(const Vec3& self, double heading, const float* o) const {
  const Vec3 size = volume_.Size();
  double phi = o[0] * kPi;
  if (relative_bearing_) phi += heading;
  const double dp = o[1] * std::max(size.x(), size.y()), dz = o[2] * size.z();
  return Vec3(self.x() + dp * std::cos(phi), self.y() + dp * std::sin(phi), self.z() + dz);
}

void ObservationCodec::WriteRingGaps(const VehicleState& self, const Vec3* mates, float* o) const {
  const Vec3 evader = ReadRelative(self.position, self.heading, o + EvaderOffset(num_hunters_));
  auto bearing = [&](const Vec3& p) { return std::atan2(p.y() - evader.y(), p.x() - evader.x()); };
  const double own = bearing(self.position);
  double ahead = 2 * kPi, behind = 2 * kPi;
  // The mates, then self (the order LargestBearingGap was first given them).
  absl::InlinedVector<Vec3, 16> ring(mates, mates + num_hunters_ - 1);
  for (const Vec3& mate : ring) {
    const double b = bearing(mate);
    ahead = std::min(ahead, AngleFromTo(own, b));
    behind = std::min(behind, AngleFromTo(b, own));
  }
  ring.push_back(self.position);
  const double largest = LargestBearingGap(ring.data(), ring.size(), evader);
  float* g = o + SonarOffset(num_hunters_) + 2 * geometry::kSonarZones +
             (evader_velocity_ ? 2 : 0) + (ring_progress_ ? 1 : 0);
  g[0] = static_cast<float>(ahead / kPi - 1.0);
  g[1] = static_cast<float>(behind / kPi - 1.0);
  g[2] = static_cast<float>(largest / kPi - 1.0);
}

ObservationView ObservationCodec::Decode(const float* o) const {
  const Vec3 size = volume_.Size();
  ObservationView v;
  for (int a = 0; a < 3; ++a) v.self[a] = volume_.min[a] + (o[a] + 1.0) * 0.5 * size[a];
  v.heading = o[3] * kPi;
  v.u = (o[4] + 1.0) * 0.5 * vehicle_.u_max;
  v.w = o[5] * vehicle_.w_max;
  v.r = o[6] * DegToRad(kYawRateScale);
  auto target = [&](int n) { return ReadRelative(v.self, v.heading, o + n); };
  v.mates.reserve(num_hunters_ - 1);
  for (int slot = 1; slot < num_hunters_; ++slot) v.mates.push_back(target(MateOffset(slot)));
  v.evader = target(EvaderOffset(num_hunters_));
  // The centroid follows from self and mates.
  const double half_fov = DegToRad(sonar_.half_fov_deg);
  const float* z = o + SonarOffset(num_hunters_);
  for (int k = 0; k < geometry::kSonarZones; ++k) {
    v.sonar_bearing[k] = z[2 * k] * half_fov;
    v.sonar_distance[k] = z[2 * k + 1] * sonar_.range_m;
  }
  return v;
}

void ObservationCodec::EncodeGlobalState(const std::vector<VehicleState>& hunters,
                                         const Vec3& evader, const Vec3& evader_velocity,
                                         double t_fraction, float* out) const {
  int n = 0;
  for (const auto& h : hunters) {
    out[n++] = static_cast<float>(h.position.x());
    out[n++] = static_cast<float>(h.position.y());
    out[n++] = static_cast<float>(h.position.z());
    out[n++] = static_cast<float>(h.heading);
    out[n++] = static_cast<float>(h.u);
    out[n++] = static_cast<float>(h.w);
    out[n++] = static_cast<float>(h.r);
  }
  for (int a = 0; a < 3; ++a) out[n++] = static_cast<float>(evader[a]);
  for (int a = 0; a < 3; ++a) out[n++] = static_cast<float>(evader_velocity[a]);
  out[n++] = static_cast<float>(t_fraction);
}

VehicleState ObservationCodec::HunterFromGlobal(const float* global, int hunter) const {
  const float* s = global + hunter * kHunterState;
  VehicleState v;
  v.position = Vec3(s[0], s[1], s[2]);
  v.heading = s[3];
  v.u = s[4];
  v.w = s[5];
  v.r = s[6];
  return v;
}

void ObservationCodec::CentralState(const float* global, int first, float* out) const {
  const Vec3 size = volume_.Size();
  auto position = [&](const float* p) {
    for (int a = 0; a < 3; ++a) {
      *out++ = static_cast<float>(2.0 * (p[a] - volume_.min[a]) / size[a] - 1.0);
    }
  };
  for (int k = 0; k < num_hunters_; ++k) {
    const float* s = global + ((first + k) % num_hunters_) * kHunterState;
    position(s);
    *out++ = static_cast<float>(std::cos(s[3]));
    *out++ = static_cast<float>(std::sin(s[3]));
    *out++ = static_cast<float>(2.0 * s[4] / vehicle_.u_max - 1.0);
    *out++ = static_cast<float>(s[5] / vehicle_.w_max);
    *out++ = static_cast<float>(s[6] / DegToRad(kYawRateScale));
  }
  const float* e = global + num_hunters_ * kHunterState;
  position(e);
  for (int a = 0; a < 3; ++a) *out++ = static_cast<float>(e[3 + a] / vehicle_.u_max);
  *out++ = e[6];
}

}  // namespace auvhunt::sim

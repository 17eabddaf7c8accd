#include "geometry/obstacle_motion.h"

#include <algorithm>
#include <cmath>

#include "common/angles.h"

namespace auvhunt::geometry {
namespace {

// The point at arc length `s` along the polyline `points` (s in [0, length]).
Vec3 AlongPolyline(const std::vector<Vec3>& points, bool closed, double s) {
  const size_t n = points.size();
  const size_t segments = closed ? n : n - 1;
  for (size_t i = 0; i < segments; ++i) {
    const Vec3& a = points[i];
    const Vec3& b = points[(i + 1) % n];
    const double len = (b - a).norm();
    if (s <= len) return len > 0 ? Vec3(a + (s / len) * (b - a)) : a;
    s -= len;
  }
  return closed ? points[0] : points[n - 1];
}

double PolylineLength(const std::vector<Vec3>& points, bool closed) {
  double length = 0;
  for (size_t i = 0; i + 1 < points.size(); ++i) length += (points[i + 1] - points[i]).norm();
  if (closed) length += (points.front() - points.back()).norm();
  return length;
}

Vec3 PathDisplacement(const ObstacleMotion& m, double t) {
  const double length = PolylineLength(m.path, m.loop);
  if (!(length > 0)) return Vec3::Zero();
  double s = m.speed * std::max(0.0, t);
  if (m.loop) {
    s = std::fmod(s, length);
  } else {
    s = std::fmod(s, 2 * length);
    if (s > length) s = 2 * length - s;  // on the way back
  }
  return AlongPolyline(m.path, m.loop, s) - m.path[0];
}

// ∫₀ᵗ v_c(τ) dτ at the depth z for the current of docs/model.md#currents,
// v_c(t) = V_c · n · sin(2π t / P) (scaled by 1 − depth / volume depth for
// the shear preset): V_c · n · P / (2π) · (1 − cos(2π t / P)).
Vec3 DriftDisplacement(const Layout& layout, double z, double t) {
  if (!layout.current || layout.current->speed == 0.0) return Vec3::Zero();
  const CurrentSpec& c = *layout.current;
  double scale = 1.0;
  if (c.preset == "shear") {
    scale = std::clamp(1.0 - (z - layout.volume.min.z()) / layout.volume.Size().z(), 0.0, 1.0);
  }
  const double w = 2.0 * kPi / c.period;
  return scale * c.speed * (1.0 - std::cos(w * t)) / w * c.direction.normalized();
}

}  // namespace

Vec3 ObstacleDisplacement(const ObstacleSpec& obstacle, const Layout& layout, double t) {
  const ObstacleMotion& m = obstacle.motion;
  switch (m.kind) {
    case ObstacleMotion::Kind::kStatic:
      return Vec3::Zero();
    case ObstacleMotion::Kind::kVelocity:
      return t * m.velocity;
    case ObstacleMotion::Kind::kPath:
      return PathDisplacement(m, t);
    case ObstacleMotion::Kind::kDrift:
      return DriftDisplacement(layout, obstacle.box.Center().z(), t);
  }
  return Vec3::Zero();
}

Box ObstacleBoxAt(const ObstacleSpec& obstacle, const Layout& layout, double t) {
  const Vec3 d = ObstacleDisplacement(obstacle, layout, t);
  return Box{obstacle.box.min + d, obstacle.box.max + d};
}

}  // namespace auvhunt::geometry

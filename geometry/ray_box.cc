#include "geometry/ray_box.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace auvhunt::geometry {

double RayBoxDistance(const Vec3& origin, const Vec3& direction, const Box& box, double max_range) {
  double t_near = 0.0;
  double t_far = max_range;
  for (int i = 0; i < 3; ++i) {
    const double d = direction[i];
    if (std::abs(d) < 1e-12) {
      if (origin[i] < box.min[i] || origin[i] > box.max[i]) return max_range;
      continue;
    }
    const double inv = 1.0 / d;
    double t0 = (box.min[i] - origin[i]) * inv;
    double t1 = (box.max[i] - origin[i]) * inv;
    if (t0 > t1) std::swap(t0, t1);
    t_near = std::max(t_near, t0);
    t_far = std::min(t_far, t1);
    if (t_near > t_far) return max_range;
  }
  return t_near;
}

double SegmentSegmentDistance(const Vec3& p0, const Vec3& p1, const Vec3& q0, const Vec3& q1) {
  const Vec3 d1 = p1 - p0;
  const Vec3 d2 = q1 - q0;
  const Vec3 r = p0 - q0;
  const double a = d1.squaredNorm();
  const double e = d2.squaredNorm();
  const double f = d2.dot(r);
  constexpr double kEps = 1e-12;
  double s = 0.0;
  double t = 0.0;
  if (a <= kEps && e <= kEps) return r.norm();
  if (a <= kEps) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= kEps) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2);
      const double denom = a * e - b * b;
      s = denom > kEps ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1.0) {
        t = 1.0;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  return ((p0 + s * d1) - (q0 + t * d2)).norm();
}

}  // namespace auvhunt::geometry

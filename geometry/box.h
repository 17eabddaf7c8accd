// Axis-aligned boxes and the small vector type used in geometry headers.
#ifndef AUVHUNT_GEOMETRY_BOX_H_
#define AUVHUNT_GEOMETRY_BOX_H_

#include <Eigen/Core>

namespace auvhunt::geometry {

using Vec3 = Eigen::Vector3d;

// An axis-aligned box [min, max] (metres, world frame of
// docs/model.md#world-and-obstacles).
struct Box {
  Vec3 min = Vec3::Zero();
  Vec3 max = Vec3::Zero();

  Vec3 Center() const { return 0.5 * (min + max); }
  Vec3 Size() const { return max - min; }
  bool Contains(const Vec3& p) const {
    return (p.array() >= min.array()).all() && (p.array() <= max.array()).all();
  }
  // The box grown by `margin` on every side.
  Box Inflated(double margin) const { return Box{min.array() - margin, max.array() + margin}; }
  // Euclidean distance from `p` to the box (0 inside).
  double Distance(const Vec3& p) const {
    Vec3 d = (min - p).cwiseMax(p - max).cwiseMax(0.0);
    return d.norm();
  }
};

}  // namespace auvhunt::geometry

#endif  // AUVHUNT_GEOMETRY_BOX_H_

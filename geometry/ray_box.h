// Closed-form primitives behind the exact sonar and vehicle-vehicle checks.
#ifndef AUVHUNT_GEOMETRY_RAY_BOX_H_
#define AUVHUNT_GEOMETRY_RAY_BOX_H_

#include "geometry/box.h"

namespace auvhunt::geometry {

// Distance along the unit `direction` from `origin` to the first point of
// `box` (slab test, Kay & Kajiya 1986; 0 when the origin is inside), or
// `max_range` when the ray misses the box within that range.
double RayBoxDistance(const Vec3& origin, const Vec3& direction, const Box& box, double max_range);

// Smallest distance between segments [p0, p1] and [q0, q1]
// (Ericson, Real-Time Collision Detection, §5.1.9).
double SegmentSegmentDistance(const Vec3& p0, const Vec3& p1, const Vec3& q0, const Vec3& q1);

}  // namespace auvhunt::geometry

#endif  // AUVHUNT_GEOMETRY_RAY_BOX_H_

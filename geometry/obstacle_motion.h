// Where a moving obstacle is at a given time: the closed forms of the
// motions a layout may give an obstacle (ObstacleMotion, docs/layouts.md).
// Positions depend on the time alone, so a World shared by many episodes
// needs no per-episode obstacle state.
#ifndef AUVHUNT_GEOMETRY_OBSTACLE_MOTION_H_
#define AUVHUNT_GEOMETRY_OBSTACLE_MOTION_H_

#include "geometry/box.h"
#include "geometry/layout.h"

namespace auvhunt::geometry {

// Displacement (m) of `obstacle` from its written box at time `t` (s) of an
// episode of `layout` (whose current and volume a drifting obstacle needs).
// Zero for a static obstacle and at t = 0.
Vec3 ObstacleDisplacement(const ObstacleSpec& obstacle, const Layout& layout, double t);

// The obstacle's box at time `t`: its written box moved by the displacement.
Box ObstacleBoxAt(const ObstacleSpec& obstacle, const Layout& layout, double t);

}  // namespace auvhunt::geometry

#endif  // AUVHUNT_GEOMETRY_OBSTACLE_MOTION_H_

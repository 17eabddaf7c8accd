// Dense obstacle fields: many thin full-depth boxes scattered over a layout,
// for layouts with hundreds or thousands of obstacles (the bullet back-end's
// use, BENCHMARKS.md "Large layouts"), the same on every machine for a seed.
#ifndef AUVHUNT_GEOMETRY_OBSTACLE_FIELD_H_
#define AUVHUNT_GEOMETRY_OBSTACLE_FIELD_H_

#include <cstdint>

#include "absl/status/statusor.h"
#include "geometry/layout.h"

namespace auvhunt::geometry {

// What to scatter. Defaults: pillars of 1 x 6 m, 15 m clear of the starts.
struct ObstacleFieldConfig {
  int count = 256;            // boxes to add, in [0, 4096] with the layout's own
  double width_m = 1.0;       // the thin side, > 0
  double length_m = 6.0;      // the long side (along x or y at random), >= width_m
  double clearance_m = 15.0;  // horizontal distance kept from every start and the goal, >= 0
};

// `base` with config.count boxes added after its own obstacles. The RNG is
// std::mt19937_64 seeded with `seed`, its doubles (x >> 11)·2⁻⁵³; each box
// draws its orientation (long side along x below 0.5), then its centre's y
// and x (inset so the box stays inside the volume), and is redrawn (at most
// 1000 times) while it comes within clearance_m of a hunter start, the
// evader's start or goal. INVALID_ARGUMENT naming the field for a
// bad config or a total over Layout's obstacle limit; RESOURCE_EXHAUSTED when
// a box finds no place.
absl::StatusOr<Layout> AddObstacleField(Layout base, const ObstacleFieldConfig& config,
                                        uint64_t seed);

}  // namespace auvhunt::geometry

#endif  // AUVHUNT_GEOMETRY_OBSTACLE_FIELD_H_

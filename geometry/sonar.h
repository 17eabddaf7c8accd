// The forward-looking sonar's configuration and reading (SPEC §3.2).
#ifndef AUVHUNT_GEOMETRY_SONAR_H_
#define AUVHUNT_GEOMETRY_SONAR_H_

#include <array>

namespace auvhunt::geometry {

// Which ray-casting back-end answers sonar queries.
enum class SonarBackend {
  kAuto,    // exact when the world is boxes only, octree otherwise
  kExact,   // analytic ray-box (slab) tests against the layout's boxes
  kOctree,  // OctoMap castRay through the occupancy octree
};

inline constexpr int kSonarZones = 6;

// Fan geometry. Zone k (k = 1..zones) covers relative bearings
// [half_fov − w·k, half_fov − w·(k−1)] with w = 2·half_fov/zones, so zone 1
// is port-forward (CCW-positive bearings) and the last zone starboard.
struct SonarConfig {
  double range_m = 50.0;       // > 0
  double half_fov_deg = 45.0;  // (0, 180)
  int rays_per_zone = 5;       // rays at the centres of equal sub-sectors, >= 1
};

// One zone's report: relative bearing (rad, CCW-positive from the heading)
// and distance (m) of its nearest hit; no hit = (zone centre, range).
struct SonarZone {
  double bearing = 0.0;
  double distance = 0.0;
  bool hit = false;
};

struct SonarReading {
  std::array<SonarZone, kSonarZones> zones;
  // The smallest zone distance (range when nothing is seen).
  double nearest = 0.0;
};

}  // namespace auvhunt::geometry

#endif  // AUVHUNT_GEOMETRY_SONAR_H_

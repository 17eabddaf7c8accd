// The forward-looking sonar's configuration and reading
// (docs/model.md#sensing-sonar).
#ifndef AUVHUNT_GEOMETRY_SONAR_H_
#define AUVHUNT_GEOMETRY_SONAR_H_

#include <array>
#include <string>

namespace auvhunt::geometry {

// Which back-end answers sonar queries (and, for kBullet, the capsule
// collision checks too).
enum class SonarBackend {
  kAuto,    // octree for a .bt map; for boxes exact below kBulletFromObstacles, bullet from it
  kExact,   // analytic ray-box (slab) tests against every box in range
  kOctree,  // OctoMap castRay through the occupancy octree
  kBullet,  // the same slab and FCL capsule tests, on the boxes a Bullet
            // bounding-volume tree (btDbvt) or a grid (geometry/box_grid.h:
            // the capsule checks' boxes, and from kGridFromObstacles boxes
            // the sonar's, each zone's rays walked together) finds near the
            // query: kExact's answers bit for bit, at a cost that follows
            // the nearby boxes
};

// From this many obstacles kAuto picks kBullet (BENCHMARKS.md, "Large
// layouts": below it the plain loop is as fast).
inline constexpr int kBulletFromObstacles = 32;
// From this many static boxes kBullet's sonar walks each zone's rays through
// the grid instead of testing each zone's boxes from the tree (faster from a
// few hundred, BENCHMARKS.md "A zone's rays walked together").
inline constexpr int kGridFromObstacles = 256;

// "auto", "exact", "octree", "bullet".
const char* SonarBackendName(SonarBackend backend);
// Sets *backend from a name ("" = auto); false for an unknown one.
bool ParseSonarBackend(const std::string& name, SonarBackend* backend);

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

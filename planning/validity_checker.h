// Which hunter positions and straight motions a planner may use: inside the
// volume by a margin, and with the safety capsule
// (docs/model.md#vehicles-and-control) clear of every obstacle at any heading,
// optionally also outside keep-out spheres (the evader's perception while the
// team gathers). OMPL-free; thread-safe (every query is const on an immutable
// World).
#ifndef AUVHUNT_PLANNING_VALIDITY_CHECKER_H_
#define AUVHUNT_PLANNING_VALIDITY_CHECKER_H_

#include <memory>
#include <vector>

#include "geometry/world.h"

namespace auvhunt::planning {

using Vec3 = geometry::Vec3;

// How obstacle proximity is decided. Both give the same answers on box
// layouts (tests/planning/validity_checker_test.cc); kExact is the faster
// (BENCHMARKS.md, "Planning"). A map without boxes (.bt) always uses the
// world's own octree query.
enum class ValidityBackend {
  kExact,  // Euclidean point–box distance against every box
  kFcl,    // FCL sphere–box collision against every box
};

struct ValidityConfig {
  // Extra distance (m, >= 0) kept between the capsule and any obstacle. The
  // capsule at any heading lies in the sphere of radius length/2 + radius
  // (2 m for the capsule of docs/model.md#vehicles-and-control), so a position
  // is free when no obstacle lies within that radius plus this clearance.
  double clearance_m = 3.0;
  // Distance (m, >= 0) kept inside the volume's x, y faces and z faces.
  double wall_margin_m = 5.0;
  double depth_margin_m = 3.0;
  // Straight motions are checked at samples at most this far apart (m, > 0);
  // it must stay below clearance_m + the capsule's reach to rule out
  // tunnelling through a corner.
  double motion_resolution_m = 1.0;
  ValidityBackend backend = ValidityBackend::kExact;
};

// A sphere the path must stay out of.
struct KeepOut {
  Vec3 centre = Vec3::Zero();
  double radius = 0.0;  // m
};

class ValidityChecker {
 public:
  // `world` must outlive the checker; `config` must have non-negative
  // margins and a positive resolution (checked, aborts otherwise).
  ValidityChecker(const geometry::World& world, const ValidityConfig& config = {});
  ~ValidityChecker();
  ValidityChecker(const ValidityChecker&) = delete;
  ValidityChecker& operator=(const ValidityChecker&) = delete;

  const ValidityConfig& config() const { return config_; }
  const geometry::World& world() const { return world_; }
  // The obstacle distance below which a position is invalid (m).
  double inflation_m() const { return inflation_; }
  // Checks against the obstacles where they are at `time_s` from now on (a
  // world with moving obstacles; planning takes them as they are at plan
  // time). Starts at 0.
  void SetObstacleTime(double time_s);
  // The obstacles' boxes as checked: where they are at the set time.
  const std::vector<geometry::Box>& boxes() const;

  // True when `p` is inside the volume by the margins, clear of obstacles
  // and outside every keep-out sphere (`keep_out` may be null).
  bool IsValid(const Vec3& p, const std::vector<KeepOut>* keep_out = nullptr) const;
  // Obstacle and volume test only.
  bool IsFree(const Vec3& p) const;
  // True when every sample of the straight motion a → b is valid (endpoints
  // included).
  bool MotionValid(const Vec3& a, const Vec3& b,
                   const std::vector<KeepOut>* keep_out = nullptr) const;

 private:
  struct Impl;
  const geometry::World& world_;
  ValidityConfig config_;
  double inflation_ = 0.0;
  std::unique_ptr<Impl> impl_;
};

}  // namespace auvhunt::planning

#endif  // AUVHUNT_PLANNING_VALIDITY_CHECKER_H_

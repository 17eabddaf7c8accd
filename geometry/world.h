// The immutable geometry of one layout: obstacles as boxes, as an OctoMap
// octree and as FCL collision objects, with the queries the simulation,
// planner and service need. A World is built once per layout and shared
// `const` by every episode; every query is thread-safe.
#ifndef AUVHUNT_GEOMETRY_WORLD_H_
#define AUVHUNT_GEOMETRY_WORLD_H_

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"
#include "geometry/box.h"
#include "geometry/layout.h"
#include "geometry/sonar.h"

namespace octomap {
class OcTree;
}  // namespace octomap

namespace auvhunt::geometry {

// A vehicle's position and heading ψ (rad, from +x towards +y).
struct Pose {
  Vec3 position = Vec3::Zero();
  double heading = 0.0;
};

// The safety envelope: a capsule along the heading
// (docs/model.md#vehicles-and-control). Its segment has length `length`, so it
// measures length + 2·radius tip to tip.
struct CapsuleShape {
  double radius = 1.0;  // m, > 0
  double length = 2.0;  // m, >= 0
};

// Options for building a World. Defaults follow docs/model.md
// (#world-and-obstacles to #sensing-sonar) and the measurements in
// BENCHMARKS.md.
struct WorldOptions {
  // Octree voxel size (m), > 0. Only obstacle surfaces are inserted.
  double octree_resolution_m = 1.0;
  // Build the octree even when the layout's boxes make it unnecessary for
  // the chosen sonar backend (needed for octree sonar or comparisons).
  bool build_octree = true;
  // The most cells a box octree may mark (OctreeSurfacePoints): Build refuses
  // a layout over it with RESOURCE_EXHAUSTED before any work, since one box
  // of 5000 x 5000 m takes > 3 GB at 1 m. 4 million marks take ~0.3 s.
  int64_t max_octree_points = 4'000'000;
  // The most bytes the horizontal box grid (bullet back-end) may take: a
  // grid whose cells would list more is built with coarser cells
  // (BoxGrid::Plan), down to one cell, so its cost is bounded whatever the
  // boxes; the answers stay the same.
  size_t max_grid_bytes = size_t{64} << 20;
  // A layout's .bt map is read only when it is a regular file of at most
  // this many bytes.
  uint64_t max_map_bytes = 512ull << 20;
  // Which back-end CastSonar uses by default, and for kBullet the capsule
  // checks too. kAuto = the octree when a .bt map is loaded; for boxes,
  // exact ray-box tests below kBulletFromObstacles and the bullet tree from
  // it (the same answers either way, geometry/sonar.h).
  SonarBackend sonar_backend = SonarBackend::kAuto;
  SonarConfig sonar;
  CapsuleShape capsule;
};

// Result of a motion check.
struct MotionCheck {
  bool collides = false;
  // Fraction in [0, 1] of the motion at the first colliding sample
  // (1 when nothing collides).
  double first_contact = 1.0;
};

// The cells a box octree of `layout` at `resolution_m` marks: every obstacle's
// surface clipped to the volume, sampled at the resolution (an upper bound on
// its leaves and the work of building it).
int64_t OctreeSurfacePoints(const Layout& layout, double resolution_m);

// The buffers a sonar cast reuses, so that casting allocates nothing once
// they have grown. One thread uses one at a time; an episode keeps its own.
struct SonarScratch {
  std::vector<const Box*> near;                   // exact: the static boxes in range
  std::vector<int> in_fan;                        // bullet: the boxes in the fan's bounds
  std::array<Box, kSonarZones> zone_bounds;       // bullet: each zone's sector, boxed
  std::vector<std::pair<double, int>> zone_near;  // bullet: a zone's boxes, nearest first
  std::vector<Vec3> fan_directions;               // grid: every ray's direction
  std::vector<double> fan_distances;              // grid: every ray's static distance
  std::vector<Box> moved;                         // the moving boxes in range, now
};

class World {
 public:
  // Builds the world of a validated layout (from ParseLayout).
  // INVALID_ARGUMENT for bad options; NOT_FOUND / INVALID_ARGUMENT when the
  // layout's .bt map cannot be read; RESOURCE_EXHAUSTED ("obstacles: ...")
  // when octree sonar is asked for and the box octree would mark more than
  // options.max_octree_points cells (with another back-end the world is
  // built without an octree: has_octree() false), or its map is over
  // options.max_map_bytes.
  static absl::StatusOr<std::shared_ptr<const World>> Build(const Layout& layout,
                                                            const WorldOptions& options = {});

  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  const Layout& layout() const { return layout_; }
  const WorldOptions& options() const { return options_; }
  // The obstacle boxes (empty for a pure .bt map), moving ones where they
  // are at t = 0.
  const std::vector<Box>& boxes() const { return boxes_; }
  // True when some obstacle moves (ObstacleMotion): then every query below
  // depends on its `time_s`, the time (s) since the episode began.
  bool has_moving_obstacles() const { return !moving_.empty(); }
  // Every obstacle's box at `time_s`, in the layout's order.
  std::vector<Box> BoxesAt(double time_s) const;
  // Replaces *out with the boxes at `time_s` that overlap `query` (touching
  // counts), in the layout's order: the static ones through the bullet tree
  // when the default back-end is bullet, by a loop otherwise.
  void BoxesOverlapping(const Box& query, double time_s, std::vector<Box>* out) const;
  const Box& volume() const { return layout_.volume; }
  // True when an octree is available: loaded from a .bt map, or (for box
  // layouts with build_octree, within max_octree_points) built from the boxes on first use — octree
  // sonar, octree_leaf_count(), octree_memory_bytes() — once, thread-safely.
  bool has_octree() const;
  // True once the octree exists (a .bt map, or a box octree something asked
  // for): worlds that never cast octree sonar never pay for one.
  bool octree_built() const;
  // The default backend after resolving kAuto.
  SonarBackend default_sonar_backend() const { return default_backend_; }
  // Number of occupied leaves and memory use of the octree (0 without one);
  // building it if it is not built yet.
  size_t octree_leaf_count() const;
  size_t octree_memory_bytes() const;
  // What the world holds, counted from its structures: the layout, the
  // boxes, the FCL objects, the bullet tree, the box grid and (once built)
  // the octree. Never builds anything.
  size_t memory_bytes() const;
  // The box grid's cells and their side (m), 0 without a grid.
  int grid_cells() const;
  double grid_cell_m() const;

  // Sonar fan at `pose` (docs/model.md#sensing-sonar) with the default backend
  // (kAuto) or a chosen one, the obstacles where they are at `time_s`. A
  // backend that is unavailable (octree not built; exact on a .bt map) falls
  // back to the default; moving obstacles are ray-cast exactly whatever the
  // back-end.
  // `scratch` (null: this thread's own) holds the cast's buffers.
  SonarReading CastSonar(const Pose& pose, SonarBackend backend = SonarBackend::kAuto,
                         double time_s = 0.0, SonarScratch* scratch = nullptr) const;
  // Distance along unit `direction` from `origin` to the first obstacle
  // (moving ones where they are at `time_s`), or `max_range` when nothing is
  // hit within it.
  double CastRay(const Vec3& origin, const Vec3& direction, double max_range, SonarBackend backend,
                 double time_s = 0.0) const;

  // True when the safety capsule at `pose` touches an obstacle (FCL), the
  // obstacles where they are at `time_s`.
  bool CapsuleCollides(const Pose& pose, double time_s = 0.0) const;
  // Checks the capsule along the straight motion from `from` at `from_time_s`
  // to `to` at `to_time_s` (heading interpolated the short way, moving
  // obstacles at the interpolated time) at samples no further apart than half
  // the capsule radius in the capsule's sweep relative to every obstacle, so
  // nothing can tunnel through a wall.
  MotionCheck CheckMotion(const Pose& from, const Pose& to, double from_time_s = 0.0,
                          double to_time_s = 0.0) const;
  // How far the capsule moves relative to the obstacles, at most, going from
  // `from` to `to` in `duration_s` (m): its displacement, its tips' turn and
  // the fastest obstacle's travel. CheckMotion samples every half radius of it.
  double MotionSweep(const Pose& from, const Pose& to, double duration_s) const;
  // Distance (m) from the capsule at `pose` to the nearest obstacle at
  // `time_s`, 0 when touching; capped at `max_distance`.
  double Clearance(const Pose& pose, double max_distance = 1000.0, double time_s = 0.0) const;
  // True when `p` lies inside an obstacle grown by `margin` (m) at `time_s`.
  bool PointInObstacle(const Vec3& p, double margin = 0.0, double time_s = 0.0) const;
  // The fastest any obstacle moves (m/s; 0 without moving obstacles).
  double max_obstacle_speed() const { return max_obstacle_speed_; }
  // True when `p` lies inside the volume.
  bool InsideVolume(const Vec3& p) const { return layout_.volume.Contains(p); }

 private:
  struct Impl;
  // How the static boxes a sonar ray may hit are found, one way per
  // back-end (each takes the exact back-end's minimum over a superset of the
  // boxes a ray hits, so all but the octree agree bit for bit): kExact tests
  // those within range in index order; kBulletZones asks the bullet tree for
  // the fan's bounds and gives each zone its sector's boxes, nearest first;
  // kBulletGrid (from kGridFromObstacles boxes) walks each zone's rays
  // together through the box grid; kOctree casts each ray in the octree.
  enum class StaticSearch { kExact, kBulletZones, kBulletGrid, kOctree };
  // Ray j of zone k of a fan at a pose, and what it reaches.
  struct FanRays;
  World(Layout layout, WorldOptions options);
  // `backend` as it is used here: kAuto is the default; a back-end that is
  // unavailable falls back to the default (octree without one) or to the
  // octree (exact and bullet on a .bt map).
  SonarBackend Resolve(SonarBackend backend) const;
  StaticSearch SearchFor(SonarBackend backend) const;
  // Before a fan's rays: what `search` needs of the static boxes, into `s`.
  void PrepareStatic(StaticSearch search, const FanRays& fan, SonarScratch* s) const;
  // Zone k's static candidates (kBulletZones), into s->zone_near.
  void ZoneCandidates(int k, const FanRays& fan, SonarScratch* s) const;
  // The static distance of ray `ray` of zone `k` (direction `dir`).
  double StaticRay(StaticSearch search, int ray, const Vec3& dir, const FanRays& fan,
                   const SonarScratch& s) const;
  // The octree, built on first call for box layouts; null without one.
  const octomap::OcTree* OctreeOrNull() const;
  // Distance along `direction` to the octree's first occupied cell, or
  // `max_range` (the octree alone: no box, no moving obstacle).
  double OctreeRay(const Vec3& origin, const Vec3& direction, double max_range) const;
  // Fills boxes_, fixed_, moving_ and the FCL objects from the layout.
  void AddObstacles();
  // The moving obstacles' boxes at `time_s` within `reach` of `p`, into `out`.
  void MovingNear(const Vec3& p, double reach, double time_s, std::vector<Box>* out) const;

  Layout layout_;
  WorldOptions options_;
  std::vector<Box> boxes_;
  // The static obstacles' boxes: what the octree, the bullet tree and the
  // exact loops hold. Equal to boxes_ when nothing moves.
  std::vector<Box> fixed_;
  // Indices (into layout().obstacles) of the moving obstacles, and of each
  // of fixed_.
  std::vector<int> moving_;
  std::vector<int> fixed_index_;
  double max_obstacle_speed_ = 0.0;
  SonarBackend default_backend_ = SonarBackend::kExact;
  std::unique_ptr<Impl> impl_;
};

// Distance (m) between the surfaces of two capsules of `shape` at poses
// `a` and `b` (negative when they overlap).
double CapsuleDistance(const Pose& a, const Pose& b, const CapsuleShape& shape);

// Smallest distance between two points moving linearly and simultaneously
// from a0 to a1 and from b0 to b1 over the same interval (closed form).
double MinDistanceAlongMotions(const Vec3& a0, const Vec3& a1, const Vec3& b0, const Vec3& b1);

}  // namespace auvhunt::geometry

#endif  // AUVHUNT_GEOMETRY_WORLD_H_

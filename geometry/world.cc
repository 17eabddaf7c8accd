#include "geometry/world.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <fstream>
#include <limits>
#include <mutex>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "common/angles.h"
#include "common/file_guard.h"
#include "common/status_macros.h"
#include "fcl/geometry/octree/octree.h"
#include "fcl/geometry/shape/box.h"
#include "fcl/geometry/shape/capsule.h"
#include "fcl/geometry/shape/sphere.h"
#include "fcl/narrowphase/collision.h"
#include "fcl/narrowphase/collision_object.h"
#include "fcl/narrowphase/distance.h"
#include "geometry/box_grid.h"
#include "geometry/box_tree.h"
#include "geometry/obstacle_motion.h"
#include "geometry/ray_box.h"
#include "octomap/OcTree.h"

namespace auvhunt::geometry {
namespace {

using CollisionObject = fcl::CollisionObjectd;

// Rotation that maps the capsule's local z axis onto the heading direction.
fcl::Transform3d CapsuleTransform(const Pose& pose) {
  fcl::Transform3d tf = fcl::Transform3d::Identity();
  const Eigen::Vector3d axis(std::cos(pose.heading), std::sin(pose.heading), 0.0);
  tf.linear() =
      Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), axis).toRotationMatrix();
  tf.translation() = pose.position;
  return tf;
}

// Inserts the surface voxels of `box` (clipped to `volume`) into `tree`.
// Samples lie on the faces, no further apart than a voxel, so the occupied
// voxels cover the whole surface without gaps and reach at most one voxel
// beyond it.
// Samples along [a, b] at `res`: the intervals' count (at least one).
double AxisIntervals(double a, double b, double res) {
  return std::max(1.0, std::ceil((b - a) / res));
}

void InsertBoxSurface(const Box& box, const Box& volume, double res, octomap::OcTree* tree) {
  const Vec3 lo = box.min.cwiseMax(volume.min);
  const Vec3 hi = box.max.cwiseMin(volume.max);
  auto axis_samples = [res](double a, double b) {
    std::vector<double> s;
    const int n = static_cast<int>(AxisIntervals(a, b, res));
    for (int i = 0; i <= n; ++i) s.push_back(a + (b - a) * i / n);
    return s;
  };
  const auto xs = axis_samples(lo.x(), hi.x());
  const auto ys = axis_samples(lo.y(), hi.y());
  const auto zs = axis_samples(lo.z(), hi.z());
  auto mark = [tree](double x, double y, double z) {
    tree->updateNode(octomap::point3d(x, y, z), true, /*lazy_eval=*/true);
  };
  for (double y : ys)
    for (double z : zs) {
      mark(lo.x(), y, z);
      mark(hi.x(), y, z);
    }
  for (double x : xs)
    for (double z : zs) {
      mark(x, lo.y(), z);
      mark(x, hi.y(), z);
    }
  for (double x : xs)
    for (double y : ys) {
      mark(x, y, lo.z());
      mark(x, y, hi.z());
    }
}

// The horizontal sector at `o` between absolute bearings a0 <= a1 (rad) out
// to radius r, boxed, widened by 1 mm against rounding; z is o's own (the
// sonar's rays are horizontal).
Box SectorBounds(const Vec3& o, double a0, double a1, double r) {
  Vec3 lo = o, hi = o;
  auto add = [&](double a) {
    const Vec3 p(o.x() + r * std::cos(a), o.y() + r * std::sin(a), o.z());
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  };
  add(a0);
  add(a1);
  for (double k = std::ceil(a0 / (0.5 * kPi)); k * 0.5 * kPi <= a1; k += 1.0) add(k * 0.5 * kPi);
  const Vec3 slack(1e-3, 1e-3, 1e-3);
  return Box{lo - slack, hi + slack};
}

// The transform that puts a box shape centred at the origin onto `b`.
fcl::Transform3d CentredAt(const Box& b) {
  fcl::Transform3d tf = fcl::Transform3d::Identity();
  tf.translation() = b.Center();
  return tf;
}

bool Overlap(const Box& a, const Box& b) {
  return (a.min.array() <= b.max.array()).all() && (b.min.array() <= a.max.array()).all();
}

}  // namespace

int64_t OctreeSurfacePoints(const Layout& layout, double resolution_m) {
  double points = 0;  // as a double: a bad layout must not overflow the estimate
  for (const auto& o : layout.obstacles) {
    const Vec3 lo = o.box.min.cwiseMax(layout.volume.min);
    const Vec3 hi = o.box.max.cwiseMin(layout.volume.max);
    const double x = AxisIntervals(lo.x(), hi.x(), resolution_m) + 1;
    const double y = AxisIntervals(lo.y(), hi.y(), resolution_m) + 1;
    const double z = AxisIntervals(lo.z(), hi.z(), resolution_m) + 1;
    points += 2 * (y * z + x * z + x * y);
  }
  return points >= 9e18 ? INT64_MAX : static_cast<int64_t>(points);
}

struct World::Impl {
  // Loaded with a .bt map at Build; for box layouts built on first use
  // (OctreeOrNull), once, whichever thread asks first.
  std::shared_ptr<octomap::OcTree> octree;
  std::once_flag octree_once;
  std::atomic<bool> octree_built{false};
  bool octree_is_map = false;       // loaded from a .bt file
  bool octree_over_budget = false;  // a box octree would pass max_octree_points: none
  std::vector<std::unique_ptr<CollisionObject>> box_objects;
  std::unique_ptr<CollisionObject> octree_object;  // for a .bt map
  std::shared_ptr<fcl::Capsuled> capsule;
  // The static boxes' bounding-volume tree (kBullet's point and ray queries,
  // and its sonar below kGridFromObstacles boxes) and, when kBullet is the
  // default, their horizontal grid (its capsule checks, and its sonar from
  // kGridFromObstacles boxes); null without them.
  std::unique_ptr<BoxTree> tree;
  std::unique_ptr<BoxGrid> grid;
  // The moving obstacles' shapes, in World::moving_'s order.
  std::vector<std::shared_ptr<fcl::Boxd>> moving_shapes;
};

const char* SonarBackendName(SonarBackend backend) {
  switch (backend) {
    case SonarBackend::kAuto:
      return "auto";
    case SonarBackend::kExact:
      return "exact";
    case SonarBackend::kOctree:
      return "octree";
    case SonarBackend::kBullet:
      return "bullet";
  }
  return "auto";
}

bool ParseSonarBackend(const std::string& name, SonarBackend* backend) {
  for (SonarBackend b :
       {SonarBackend::kAuto, SonarBackend::kExact, SonarBackend::kOctree, SonarBackend::kBullet}) {
    if (name == SonarBackendName(b) || (name.empty() && b == SonarBackend::kAuto)) {
      *backend = b;
      return true;
    }
  }
  return false;
}

World::World(Layout layout, WorldOptions options)
    : layout_(std::move(layout)), options_(options), impl_(std::make_unique<Impl>()) {}

World::~World() = default;

absl::StatusOr<std::shared_ptr<const World>> World::Build(const Layout& layout,
                                                          const WorldOptions& options) {
  if (!(options.octree_resolution_m > 0) || !std::isfinite(options.octree_resolution_m)) {
    return absl::InvalidArgumentError("octree_resolution_m: must be > 0");
  }
  if (!(options.capsule.radius > 0) || !(options.capsule.length >= 0)) {
    return absl::InvalidArgumentError("capsule: radius must be > 0 and length >= 0");
  }
  if (!(options.sonar.range_m > 0) || !(options.sonar.half_fov_deg > 0) ||
      options.sonar.half_fov_deg >= 180 || options.sonar.rays_per_zone < 1) {
    return absl::InvalidArgumentError(
        "sonar: range_m > 0, half_fov_deg in (0, 180) and rays_per_zone >= 1 are required");
  }
  // Over the octree's budget, a world that does not need one is built
  // without it (has_octree() false); one asked for octree sonar is refused.
  bool octree_over_budget = false;
  if (options.build_octree && !layout.obstacles.empty()) {
    const int64_t points = OctreeSurfacePoints(layout, options.octree_resolution_m);
    octree_over_budget = points > options.max_octree_points;
    if (octree_over_budget && options.sonar_backend == SonarBackend::kOctree) {
      return absl::ResourceExhaustedError(absl::StrFormat(
          "obstacles: their surfaces mark %d octree cells at %g m, over the limit of %d "
          "(WorldOptions.max_octree_points: fewer or smaller obstacles, or a coarser resolution)",
          points, options.octree_resolution_m, options.max_octree_points));
    }
  }
  if (layout.octomap) {
    if (absl::Status s =
            CheckRegularFile(layout.octomap->file, options.max_map_bytes, "binary OctoMap");
        !s.ok()) {
      return absl::Status(s.code(), absl::StrCat("octomap.file: ", s.message()));
    }
  }
  std::shared_ptr<World> world(new World(layout, options));
  Impl& impl = *world->impl_;
  impl.octree_over_budget = octree_over_budget;
  impl.capsule = std::make_shared<fcl::Capsuled>(options.capsule.radius, options.capsule.length);

  world->AddObstacles();

  if (layout.octomap) {
    std::ifstream probe(layout.octomap->file, std::ios::binary);
    if (!probe) {
      return absl::NotFoundError(
          absl::StrCat("octomap.file: cannot open \"", layout.octomap->file, "\""));
    }
    auto tree = std::make_shared<octomap::OcTree>(0.1);
    if (!tree->readBinary(probe) || tree->size() == 0) {
      return absl::InvalidArgumentError(
          absl::StrCat("octomap.file: \"", layout.octomap->file, "\" is not a binary OctoMap"));
    }
    impl.octree = tree;
    impl.octree_is_map = true;
    impl.octree_built = true;
    auto fcl_tree = std::make_shared<fcl::OcTreed>(tree);
    impl.octree_object = std::make_unique<CollisionObject>(fcl_tree, fcl::Transform3d::Identity());
  }

  if (!world->fixed_.empty()) impl.tree = std::make_unique<BoxTree>(world->fixed_);
  switch (options.sonar_backend) {
    case SonarBackend::kAuto:
      world->default_backend_ = impl.octree_is_map ? SonarBackend::kOctree
                                : static_cast<int>(world->boxes_.size()) >= kBulletFromObstacles
                                    ? SonarBackend::kBullet
                                    : SonarBackend::kExact;
      break;
    case SonarBackend::kBullet:
      if (impl.octree_is_map) {
        return absl::InvalidArgumentError(
            "sonar_backend: bullet needs box obstacles; this layout uses an octomap file");
      }
      world->default_backend_ = SonarBackend::kBullet;
      break;
    case SonarBackend::kExact:
      if (impl.octree_is_map) {
        return absl::InvalidArgumentError(
            "sonar_backend: exact ray casting needs box obstacles; this layout uses an "
            "octomap file");
      }
      world->default_backend_ = SonarBackend::kExact;
      break;
    case SonarBackend::kOctree:
      if (!world->has_octree()) {
        return absl::InvalidArgumentError("sonar_backend: octree requested but build_octree=false");
      }
      world->default_backend_ = SonarBackend::kOctree;
      break;
  }
  if (world->default_backend_ == SonarBackend::kBullet && !world->fixed_.empty()) {
    impl.grid = std::make_unique<BoxGrid>(world->fixed_, options.max_grid_bytes);
  }

  if (impl.octree_is_map) {
    for (size_t i = 0; i < layout.hunters.size(); ++i) {
      Pose p{layout.hunters[i].pos, 0.0};
      if (world->PointInObstacle(p.position, options.capsule.radius)) {
        return absl::InvalidArgumentError(
            absl::StrCat("hunters[", i, "]: start lies inside the octomap's occupied space"));
      }
    }
    if (world->PointInObstacle(layout.evader.start, 1.0)) {
      return absl::InvalidArgumentError("evader.start: lies inside the octomap's occupied space");
    }
  }
  return std::shared_ptr<const World>(std::move(world));
}

void World::AddObstacles() {
  for (size_t i = 0; i < layout_.obstacles.size(); ++i) {
    const ObstacleSpec& o = layout_.obstacles[i];
    boxes_.push_back(o.box);
    auto shape = std::make_shared<fcl::Boxd>(o.box.Size());
    if (o.moving()) {
      moving_.push_back(static_cast<int>(i));
      impl_->moving_shapes.push_back(shape);
      const ObstacleMotion& m = o.motion;
      const double speed = m.kind == ObstacleMotion::Kind::kVelocity ? m.velocity.norm()
                           : m.kind == ObstacleMotion::Kind::kPath
                               ? m.speed
                               : (layout_.current ? layout_.current->speed : 0.0);
      max_obstacle_speed_ = std::max(max_obstacle_speed_, speed);
      continue;
    }
    fixed_.push_back(o.box);
    fixed_index_.push_back(static_cast<int>(i));
    fcl::Transform3d tf = fcl::Transform3d::Identity();
    tf.translation() = o.box.Center();
    impl_->box_objects.push_back(std::make_unique<CollisionObject>(shape, tf));
  }
}

bool World::has_octree() const {
  return impl_->octree_is_map || (options_.build_octree && !impl_->octree_over_budget);
}

bool World::octree_built() const { return impl_->octree_built.load(std::memory_order_acquire); }

const octomap::OcTree* World::OctreeOrNull() const {
  if (impl_->octree_is_map) return impl_->octree.get();
  if (!has_octree()) return nullptr;
  std::call_once(impl_->octree_once, [this] {
    auto tree = std::make_shared<octomap::OcTree>(options_.octree_resolution_m);
    for (const auto& b : fixed_) {
      InsertBoxSurface(b, layout_.volume, options_.octree_resolution_m, tree.get());
    }
    tree->updateInnerOccupancy();
    impl_->octree = tree;
    impl_->octree_built.store(true, std::memory_order_release);
  });
  return impl_->octree.get();
}

size_t World::octree_leaf_count() const {
  const octomap::OcTree* tree = OctreeOrNull();
  return tree ? tree->getNumLeafNodes() : 0;
}

size_t World::octree_memory_bytes() const {
  const octomap::OcTree* tree = OctreeOrNull();
  return tree ? tree->memoryUsage() : 0;
}

size_t World::memory_bytes() const {
  size_t bytes = sizeof(World) + sizeof(Impl) + layout_.name.capacity();
  for (const ObstacleSpec& o : layout_.obstacles) {
    bytes += sizeof(ObstacleSpec) + o.motion.path.capacity() * sizeof(Vec3);
  }
  bytes += layout_.hunters.capacity() * sizeof(layout_.hunters[0]);
  bytes += (boxes_.capacity() + fixed_.capacity()) * sizeof(Box);
  bytes += (moving_.capacity() + fixed_index_.capacity()) * sizeof(int);
  // Each static box's FCL object and shape (and the shared pointer's
  // control block), each moving one's shape.
  constexpr size_t kSharedBlock = 2 * sizeof(void*);
  bytes += impl_->box_objects.size() * (sizeof(std::unique_ptr<CollisionObject>) +
                                        sizeof(CollisionObject) + sizeof(fcl::Boxd) + kSharedBlock);
  bytes += impl_->moving_shapes.size() *
           (sizeof(std::shared_ptr<fcl::Boxd>) + sizeof(fcl::Boxd) + kSharedBlock);
  if (impl_->tree) bytes += impl_->tree->memory_bytes();
  if (impl_->grid) bytes += sizeof(BoxGrid) + impl_->grid->memory_bytes();
  if (octree_built()) bytes += impl_->octree->memoryUsage();
  return bytes;
}

int World::grid_cells() const { return impl_->grid ? impl_->grid->cells() : 0; }

double World::grid_cell_m() const { return impl_->grid ? impl_->grid->cell_m() : 0.0; }

std::vector<Box> World::BoxesAt(double time_s) const {
  std::vector<Box> boxes = boxes_;
  for (int i : moving_) boxes[i] = ObstacleBoxAt(layout_.obstacles[i], layout_, time_s);
  return boxes;
}

void World::BoxesOverlapping(const Box& query, double time_s, std::vector<Box>* out) const {
  out->clear();
  thread_local std::vector<std::pair<int, Box>> found;  // (layout index, box now)
  found.clear();
  if (default_backend_ == SonarBackend::kBullet && impl_->tree) {
    thread_local std::vector<int> near;
    impl_->tree->Overlapping(query, &near);
    for (int i : near) found.push_back({fixed_index_[i], fixed_[i]});
  } else {
    for (size_t i = 0; i < fixed_.size(); ++i) {
      if (Overlap(fixed_[i], query)) found.push_back({fixed_index_[i], fixed_[i]});
    }
  }
  for (int i : moving_) {
    const Box now = ObstacleBoxAt(layout_.obstacles[i], layout_, time_s);
    if (Overlap(now, query)) found.push_back({i, now});
  }
  if (!moving_.empty()) {
    std::sort(found.begin(), found.end(),
              [](const auto& a, const auto& b) { return a.first < b.first; });
  }
  for (const auto& entry : found) out->push_back(entry.second);
}

void World::MovingNear(const Vec3& p, double reach, double time_s, std::vector<Box>* out) const {
  out->clear();
  for (int i : moving_) {
    const Box b = ObstacleBoxAt(layout_.obstacles[i], layout_, time_s);
    if (b.Distance(p) <= reach) out->push_back(b);
  }
}

SonarBackend World::Resolve(SonarBackend backend) const {
  if (backend == SonarBackend::kAuto) backend = default_backend_;
  if (backend == SonarBackend::kOctree && !has_octree()) backend = default_backend_;
  if ((backend == SonarBackend::kExact || backend == SonarBackend::kBullet) &&
      impl_->octree_is_map) {
    backend = SonarBackend::kOctree;
  }
  return backend;
}

double World::CastRay(const Vec3& origin, const Vec3& direction, double max_range,
                      SonarBackend backend, double time_s) const {
  backend = Resolve(backend);
  double best = max_range;
  if (!moving_.empty()) {
    thread_local std::vector<Box> moved;
    MovingNear(origin, max_range, time_s, &moved);
    for (const Box& b : moved) best = std::min(best, RayBoxDistance(origin, direction, b, best));
  }
  if (backend == SonarBackend::kBullet && impl_->tree) {
    thread_local std::vector<int> near;
    impl_->tree->AlongRay(origin, origin + max_range * direction, &near);
    for (int i : near) best = std::min(best, RayBoxDistance(origin, direction, fixed_[i], best));
    return best;
  }
  if (backend == SonarBackend::kExact || backend == SonarBackend::kBullet) {
    for (const auto& b : fixed_) {
      const double t = RayBoxDistance(origin, direction, b, best);
      if (t < best) best = t;
    }
    return best;
  }
  return std::min(best, OctreeRay(origin, direction, max_range));
}

double World::OctreeRay(const Vec3& origin, const Vec3& direction, double max_range) const {
  const octomap::point3d o(origin.x(), origin.y(), origin.z());
  const octomap::point3d d(direction.x(), direction.y(), direction.z());
  const octomap::OcTree* tree = OctreeOrNull();
  octomap::point3d center;
  if (!tree->castRay(o, d, center, /*ignoreUnknownCells=*/true, max_range)) return max_range;
  octomap::point3d hit;
  double dist;
  if (tree->getRayIntersection(o, d, center, hit)) {
    dist = (hit - o).norm();
  } else {
    dist = (center - o).norm();
  }
  return std::min(dist, max_range);
}

// Ray j of zone k of a fan at `pose`: its bearing and direction (one
// expression for every back-end, so they all cast the same rays bit for bit).
struct World::FanRays {
  FanRays(const Pose& p, const SonarConfig& cfg)
      : pose(p),
        half_fov(DegToRad(cfg.half_fov_deg)),
        zone_width(2.0 * half_fov / kSonarZones),
        ray_width(zone_width / cfg.rays_per_zone),
        range(cfg.range_m),
        rays_per_zone(cfg.rays_per_zone) {}
  double Bearing(int k, int j) const { return (half_fov - zone_width * k) - (j + 0.5) * ray_width; }
  Vec3 Direction(double bearing) const {
    const double a = pose.heading + bearing;
    return Vec3(std::cos(a), std::sin(a), 0.0);
  }
  const Pose pose;
  const double half_fov, zone_width, ray_width, range;
  const int rays_per_zone;
};

World::StaticSearch World::SearchFor(SonarBackend backend) const {
  backend = Resolve(backend);
  if (backend != SonarBackend::kExact && backend != SonarBackend::kBullet) {
    return StaticSearch::kOctree;
  }
  if (backend != SonarBackend::kBullet || impl_->tree == nullptr) return StaticSearch::kExact;
  const bool grid = impl_->grid != nullptr && static_cast<int>(fixed_.size()) >= kGridFromObstacles;
  return grid ? StaticSearch::kBulletGrid : StaticSearch::kBulletZones;
}

void World::PrepareStatic(StaticSearch search, const FanRays& fan, SonarScratch* s) const {
  const Pose& pose = fan.pose;
  s->near.clear();
  switch (search) {
    case StaticSearch::kBulletZones: {
      Box bounds{pose.position, pose.position};
      for (int k = 0; k < kSonarZones; ++k) {
        const double upper = pose.heading + fan.half_fov - fan.zone_width * k;
        s->zone_bounds[k] = SectorBounds(pose.position, upper - fan.zone_width, upper, fan.range);
        bounds = Box{bounds.min.cwiseMin(s->zone_bounds[k].min),
                     bounds.max.cwiseMax(s->zone_bounds[k].max)};
      }
      impl_->tree->Overlapping(bounds, &s->in_fan);
      return;
    }
    case StaticSearch::kExact:
      for (const auto& b : fixed_) {
        if (b.Distance(pose.position) <= fan.range) s->near.push_back(&b);
      }
      return;
    case StaticSearch::kBulletGrid:
      // The grid casts the whole fan at once: a zone's rays are followed
      // only while they could come nearer than the zone's nearest hit, the
      // only one the zone keeps (with the first ray at it), so a ray's own
      // distance may be larger than its true one only when it is not that one.
      s->fan_directions.clear();
      for (int k = 0; k < kSonarZones; ++k) {
        for (int j = 0; j < fan.rays_per_zone; ++j) {
          s->fan_directions.push_back(fan.Direction(fan.Bearing(k, j)));
        }
      }
      s->fan_distances.resize(s->fan_directions.size());
      impl_->grid->CastHorizontalFan(pose.position, s->fan_directions.data(),
                                     static_cast<int>(s->fan_directions.size()), fan.rays_per_zone,
                                     fan.range, s->fan_distances.data());
      return;
    case StaticSearch::kOctree:
      return;
  }
}

void World::ZoneCandidates(int k, const FanRays& fan, SonarScratch* s) const {
  // Nearest first, so a ray stops at the first box no closer than its hit
  // (none further can be hit sooner).
  s->zone_near.clear();
  for (int i : s->in_fan) {
    if (Overlap(fixed_[i], s->zone_bounds[k])) {
      s->zone_near.push_back({fixed_[i].Distance(fan.pose.position), i});
    }
  }
  std::sort(s->zone_near.begin(), s->zone_near.end());
}

double World::StaticRay(StaticSearch search, int ray, const Vec3& dir, const FanRays& fan,
                        const SonarScratch& s) const {
  const Vec3& o = fan.pose.position;
  double dist = fan.range;
  switch (search) {
    case StaticSearch::kBulletGrid:
      return s.fan_distances[ray];
    case StaticSearch::kBulletZones:
      for (size_t c = 0; c < s.zone_near.size() && s.zone_near[c].first < dist; ++c) {
        dist = std::min(dist, RayBoxDistance(o, dir, fixed_[s.zone_near[c].second], dist));
      }
      return dist;
    case StaticSearch::kExact:
      for (const Box* b : s.near) dist = std::min(dist, RayBoxDistance(o, dir, *b, dist));
      return dist;
    case StaticSearch::kOctree:
      return OctreeRay(o, dir, fan.range);
  }
  return dist;
}

SonarReading World::CastSonar(const Pose& pose, SonarBackend backend, double time_s,
                              SonarScratch* scratch) const {
  thread_local SonarScratch thread_scratch;  // for callers without their own
  SonarScratch& s = scratch != nullptr ? *scratch : thread_scratch;
  const StaticSearch search = SearchFor(backend);
  const FanRays fan(pose, options_.sonar);
  PrepareStatic(search, fan, &s);
  // Moving obstacles where they are now, within range: every back-end
  // ray-casts them exactly, after its own answer.
  s.moved.clear();
  if (!moving_.empty()) MovingNear(pose.position, fan.range, time_s, &s.moved);
  SonarReading reading;
  reading.nearest = fan.range;
  for (int k = 0; k < kSonarZones; ++k) {
    const double upper = fan.half_fov - fan.zone_width * k;
    SonarZone zone{upper - 0.5 * fan.zone_width, fan.range, false};
    if (search == StaticSearch::kBulletZones) ZoneCandidates(k, fan, &s);
    const bool nothing_static = (search == StaticSearch::kExact && s.near.empty()) ||
                                (search == StaticSearch::kBulletZones && s.zone_near.empty());
    const bool nothing_near = nothing_static && s.moved.empty();
    for (int j = 0; j < fan.rays_per_zone && !nothing_near; ++j) {
      const double beta = fan.Bearing(k, j);
      const int ray = k * fan.rays_per_zone + j;
      const Vec3 dir =
          search == StaticSearch::kBulletGrid ? s.fan_directions[ray] : fan.Direction(beta);
      double dist = StaticRay(search, ray, dir, fan, s);
      for (const Box& b : s.moved)
        dist = std::min(dist, RayBoxDistance(pose.position, dir, b, dist));
      if (dist < zone.distance) {
        zone.distance = dist;
        zone.bearing = beta;
        zone.hit = true;
      }
    }
    reading.zones[k] = zone;
    reading.nearest = std::min(reading.nearest, zone.distance);
  }
  return reading;
}

bool World::CapsuleCollides(const Pose& pose, double time_s) const {
  const double reach = 0.5 * options_.capsule.length + options_.capsule.radius;
  fcl::CollisionRequestd request;
  std::unique_ptr<CollisionObject> capsule;
  auto make_capsule = [&]() {
    if (!capsule)
      capsule = std::make_unique<CollisionObject>(impl_->capsule, CapsuleTransform(pose));
  };
  auto touches = [&](const CollisionObject& box) {
    make_capsule();
    fcl::CollisionResultd result;
    return fcl::collide(capsule.get(), &box, request, result) > 0;
  };
  auto collides_with = [&](size_t i) {
    return fixed_[i].Distance(pose.position) <= reach && touches(*impl_->box_objects[i]);
  };
  const Vec3 r(reach, reach, reach);
  const Box around{pose.position - r, pose.position + r};
  if (impl_->grid) {  // kBullet's
    if (impl_->grid->AnyNear(around, collides_with)) return true;
  } else {
    for (size_t i = 0; i < fixed_.size(); ++i) {
      if (collides_with(i)) return true;
    }
  }
  for (size_t m = 0; m < moving_.size(); ++m) {
    // Geometry and transform, no CollisionObject: building one would write
    // the shared shape's bounds from every thread.
    const Box b = ObstacleBoxAt(layout_.obstacles[moving_[m]], layout_, time_s);
    if (b.Distance(pose.position) > reach) continue;
    fcl::CollisionResultd result;
    if (fcl::collide(impl_->capsule.get(), CapsuleTransform(pose), impl_->moving_shapes[m].get(),
                     CentredAt(b), request, result) > 0) {
      return true;
    }
  }
  if (impl_->octree_object) {
    make_capsule();
    fcl::CollisionResultd result;
    if (fcl::collide(capsule.get(), impl_->octree_object.get(), request, result) > 0) return true;
  }
  return false;
}

double World::MotionSweep(const Pose& from, const Pose& to, double duration_s) const {
  // Tip displacement from rotation: half length × angle; a moving obstacle
  // adds its own displacement relative to the capsule.
  return (to.position - from.position).norm() +
         std::abs(WrapAngle(to.heading - from.heading)) *
             (0.5 * options_.capsule.length + options_.capsule.radius) +
         max_obstacle_speed_ * std::abs(duration_s);
}

MotionCheck World::CheckMotion(const Pose& from, const Pose& to, double from_time_s,
                               double to_time_s) const {
  const double dpsi = WrapAngle(to.heading - from.heading);
  const double sweep = MotionSweep(from, to, to_time_s - from_time_s);
  const int n = std::max(1, static_cast<int>(std::ceil(sweep / (0.5 * options_.capsule.radius))));
  for (int i = 0; i <= n; ++i) {
    const double s = static_cast<double>(i) / n;
    // The last sample is `to` itself, at `to_time_s`, bit for bit.
    const Pose p =
        i == n ? to
               : Pose{from.position + s * (to.position - from.position), from.heading + s * dpsi};
    if (CapsuleCollides(p, i == n ? to_time_s : from_time_s + s * (to_time_s - from_time_s)))
      return MotionCheck{true, s};
  }
  return MotionCheck{false, 1.0};
}

double World::Clearance(const Pose& pose, double max_distance, double time_s) const {
  double best = max_distance;
  const double reach = 0.5 * options_.capsule.length + options_.capsule.radius;
  CollisionObject capsule(impl_->capsule, CapsuleTransform(pose));
  fcl::DistanceRequestd request;
  auto distance_to = [&](const CollisionObject& box) {
    fcl::DistanceResultd result;
    const double d = fcl::distance(&capsule, &box, request, result);
    best = std::min(best, std::max(0.0, d));
  };
  for (size_t i = 0; i < fixed_.size(); ++i) {
    if (fixed_[i].Distance(pose.position) - reach > best) continue;
    distance_to(*impl_->box_objects[i]);
  }
  for (size_t m = 0; m < moving_.size(); ++m) {
    const Box b = ObstacleBoxAt(layout_.obstacles[moving_[m]], layout_, time_s);
    if (b.Distance(pose.position) - reach > best) continue;
    fcl::DistanceResultd result;
    const double d = fcl::distance(impl_->capsule.get(), CapsuleTransform(pose),
                                   impl_->moving_shapes[m].get(), CentredAt(b), request, result);
    best = std::min(best, std::max(0.0, d));
  }
  if (impl_->octree_object) {
    fcl::DistanceResultd result;
    const double d = fcl::distance(&capsule, impl_->octree_object.get(), request, result);
    if (d >= 0) best = std::min(best, d);
  }
  return best;
}

bool World::PointInObstacle(const Vec3& p, double margin, double time_s) const {
  if (default_backend_ == SonarBackend::kBullet && impl_->tree) {
    thread_local std::vector<int> near;
    const Vec3 m(margin, margin, margin);
    impl_->tree->Overlapping(Box{p - m, p + m}, &near);
    for (int i : near) {
      if (fixed_[i].Distance(p) <= margin) return true;
    }
  } else {
    for (const auto& b : fixed_) {
      if (b.Distance(p) <= margin) return true;
    }
  }
  for (int i : moving_) {
    if (ObstacleBoxAt(layout_.obstacles[i], layout_, time_s).Distance(p) <= margin) return true;
  }
  if (impl_->octree_object) {
    auto sphere = std::make_shared<fcl::Sphered>(std::max(margin, 1e-3));
    fcl::Transform3d tf = fcl::Transform3d::Identity();
    tf.translation() = p;
    CollisionObject probe(sphere, tf);
    fcl::CollisionRequestd request;
    fcl::CollisionResultd result;
    if (fcl::collide(&probe, impl_->octree_object.get(), request, result) > 0) return true;
  }
  return false;
}

double CapsuleDistance(const Pose& a, const Pose& b, const CapsuleShape& shape) {
  const Vec3 ha = 0.5 * shape.length * Vec3(std::cos(a.heading), std::sin(a.heading), 0.0);
  const Vec3 hb = 0.5 * shape.length * Vec3(std::cos(b.heading), std::sin(b.heading), 0.0);
  return SegmentSegmentDistance(a.position - ha, a.position + ha, b.position - hb,
                                b.position + hb) -
         2.0 * shape.radius;
}

double MinDistanceAlongMotions(const Vec3& a0, const Vec3& a1, const Vec3& b0, const Vec3& b1) {
  const Vec3 d0 = a0 - b0;
  const Vec3 dv = (a1 - a0) - (b1 - b0);
  const double vv = dv.squaredNorm();
  double t = vv > 1e-18 ? std::clamp(-d0.dot(dv) / vv, 0.0, 1.0) : 0.0;
  return (d0 + t * dv).norm();
}

}  // namespace auvhunt::geometry

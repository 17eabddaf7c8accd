// Collision queries of the World (the safety envelope of
// docs/model.md#vehicles-and-control).
#include "geometry/world.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <thread>
#include <vector>

#include "common/angles.h"
#include "fcl/geometry/shape/capsule.h"
#include "fcl/narrowphase/collision_object.h"
#include "fcl/narrowphase/distance.h"
#include "geometry/layout.h"
#include "octomap/OcTree.h"

namespace auvhunt::geometry {
namespace {

// A 100 m cube with one thin wall: x ∈ [50, 50.5], all y, z.
Layout ThinWallLayout() {
  Layout layout;
  layout.volume = Box{{0, 0, 0}, {100, 100, 100}};
  layout.hunters = {HunterStart{{10, 50, 50}, std::nullopt}};
  layout.evader.start = Vec3(90, 50, 50);
  layout.evader.goal = Vec3(90, 150, 50);
  ObstacleSpec wall;
  wall.box = Box{{50, 0, 0}, {50.5, 100, 100}};
  layout.obstacles = {wall};
  return layout;
}

std::shared_ptr<const World> BuildOrDie(const Layout& layout, WorldOptions options = {}) {
  auto world = World::Build(layout, options);
  EXPECT_TRUE(world.ok()) << world.status();
  return *world;
}

TEST(WorldTest, CapsuleTouchesWallOnlyWhenClose) {
  auto world = BuildOrDie(ThinWallLayout());
  // Capsule tip to tip is 4 m along the heading: tip at x + 2.
  EXPECT_FALSE(world->CapsuleCollides(Pose{{47.9, 50, 50}, 0.0}));
  EXPECT_TRUE(world->CapsuleCollides(Pose{{48.1, 50, 50}, 0.0}));
  // Broadside the capsule is 1 m wide each side.
  EXPECT_FALSE(world->CapsuleCollides(Pose{{48.9, 50, 50}, kPi / 2}));
  EXPECT_TRUE(world->CapsuleCollides(Pose{{49.1, 50, 50}, kPi / 2}));
}

TEST(WorldTest, NoTunnellingThroughThinWallAtFullSpeed) {
  auto world = BuildOrDie(ThinWallLayout());
  // Broadside (the thinnest profile) the capsule spans ±1 m: it clears the
  // 0.5 m wall at x ≤ 49 and x ≥ 51.5, 2.5 m apart, less than one 1 s step
  // at 5 kn (2.57 m). Checking only the end poses would tunnel.
  const double step = 5 * kKnot;
  int jumps = 0;
  for (double x0 = 48.0; x0 < 49.0; x0 += 0.01) {
    const Pose from{{x0, 50, 50}, kPi / 2};
    const Pose to{{x0 + step, 50, 50}, kPi / 2};
    if (world->CapsuleCollides(from) || world->CapsuleCollides(to)) continue;
    ++jumps;
    const MotionCheck m = world->CheckMotion(from, to);
    EXPECT_TRUE(m.collides) << "tunnelled from x=" << x0;
    EXPECT_GT(m.first_contact, 0.0);
    EXPECT_LT(m.first_contact, 1.0);
  }
  EXPECT_GT(jumps, 0) << "no start pose whose end pose also clears the wall";
}

TEST(WorldTest, MotionAlongWallDoesNotCollide) {
  auto world = BuildOrDie(ThinWallLayout());
  const MotionCheck m =
      world->CheckMotion(Pose{{45, 10, 50}, kPi / 2}, Pose{{45, 90, 50}, kPi / 2});
  EXPECT_FALSE(m.collides);
  EXPECT_DOUBLE_EQ(m.first_contact, 1.0);
}

TEST(WorldTest, ClearanceIsDistanceFromCapsuleSurface) {
  auto world = BuildOrDie(ThinWallLayout());
  EXPECT_NEAR(world->Clearance(Pose{{40, 50, 50}, 0.0}), 50 - 40 - 2, 1e-6);
  EXPECT_NEAR(world->Clearance(Pose{{40, 50, 50}, kPi / 2}), 50 - 40 - 1, 1e-6);
  EXPECT_DOUBLE_EQ(world->Clearance(Pose{{49.5, 50, 50}, 0.0}), 0.0);
  EXPECT_DOUBLE_EQ(world->Clearance(Pose{{10, 50, 50}, 0.0}, 5.0), 5.0);
}

TEST(WorldTest, VolumeAndPointQueries) {
  auto world = BuildOrDie(ThinWallLayout());
  EXPECT_TRUE(world->InsideVolume({1, 1, 1}));
  EXPECT_FALSE(world->InsideVolume({1, 1, 101}));
  EXPECT_TRUE(world->PointInObstacle({50.2, 3, 3}));
  EXPECT_FALSE(world->PointInObstacle({48, 3, 3}, 1.0));
  EXPECT_TRUE(world->PointInObstacle({49.5, 3, 3}, 1.0));
}

TEST(WorldTest, CapsuleDistanceAgreesWithFcl) {
  const CapsuleShape shape;
  auto capsule = std::make_shared<fcl::Capsuled>(shape.radius, shape.length);
  auto transform = [](const Pose& p) {
    fcl::Transform3d tf = fcl::Transform3d::Identity();
    tf.linear() =
        Eigen::Quaterniond::FromTwoVectors(
            Eigen::Vector3d::UnitZ(), Eigen::Vector3d(std::cos(p.heading), std::sin(p.heading), 0))
            .toRotationMatrix();
    tf.translation() = p.position;
    return tf;
  };
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> pos(-6, 6), ang(-kPi, kPi);
  for (int i = 0; i < 300; ++i) {
    const Pose a{{pos(rng), pos(rng), pos(rng) * 0.3}, ang(rng)};
    const Pose b{{pos(rng), pos(rng), pos(rng) * 0.3}, ang(rng)};
    const double ours = CapsuleDistance(a, b, shape);
    if (ours <= 0.05) continue;  // FCL reports -1 on overlap; compare separated pairs
    fcl::CollisionObjectd oa(capsule, transform(a)), ob(capsule, transform(b));
    fcl::DistanceRequestd request;
    fcl::DistanceResultd result;
    const double theirs = fcl::distance(&oa, &ob, request, result);
    EXPECT_NEAR(ours, theirs, 1e-3) << "pair " << i;
  }
}

TEST(WorldTest, MinDistanceAlongMotionsFindsCrossing) {
  // Two points crossing the same spot at the same time meet.
  EXPECT_NEAR(MinDistanceAlongMotions({0, 0, 0}, {10, 0, 0}, {5, -5, 0}, {5, 5, 0}), 0.0, 1e-12);
  // Parallel motion keeps the gap.
  EXPECT_NEAR(MinDistanceAlongMotions({0, 0, 0}, {10, 0, 0}, {0, 3, 0}, {10, 3, 0}), 3.0, 1e-12);
  // Endpoints closer than any interior time.
  EXPECT_NEAR(MinDistanceAlongMotions({0, 0, 0}, {1, 0, 0}, {10, 0, 0}, {9, 0, 0}), 8.0, 1e-12);
}

TEST(WorldTest, LoadsOctomapFileAsObstacleMap) {
  // Write a .bt map holding the thin wall's surface, then use it as the only
  // obstacle source.
  const std::string path = ::testing::TempDir() + "/wall.bt";
  {
    octomap::OcTree tree(0.5);
    for (double y = 0; y <= 100; y += 0.5)
      for (double z = 0; z <= 100; z += 0.5) tree.updateNode(octomap::point3d(50.25, y, z), true);
    ASSERT_TRUE(tree.writeBinary(path));
  }
  Layout layout = ThinWallLayout();
  layout.obstacles.clear();
  layout.octomap = OctomapSpec{path};
  auto world = BuildOrDie(layout);
  EXPECT_EQ(world->default_sonar_backend(), SonarBackend::kOctree);
  EXPECT_TRUE(world->boxes().empty());
  EXPECT_TRUE(world->CapsuleCollides(Pose{{49.0, 50, 50}, 0.0}));
  EXPECT_FALSE(world->CapsuleCollides(Pose{{40.0, 50, 50}, 0.0}));
  const SonarReading r = world->CastSonar(Pose{{30, 50, 50}, 0.0});
  EXPECT_NEAR(r.nearest, 20.0, 2 * 0.5 * std::sqrt(3.0));

  // A missing map is NOT_FOUND naming the field; exact sonar is refused.
  layout.octomap = OctomapSpec{path + ".missing"};
  auto missing = World::Build(layout);
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.status().code(), absl::StatusCode::kNotFound);
  EXPECT_NE(missing.status().message().find("octomap.file"), std::string::npos);
  layout.octomap = OctomapSpec{path};
  WorldOptions exact;
  exact.sonar_backend = SonarBackend::kExact;
  EXPECT_EQ(World::Build(layout, exact).status().code(), absl::StatusCode::kInvalidArgument);
  std::remove(path.c_str());
}

TEST(WorldTest, BuildsItsOctreeOnlyWhenSomethingAsksForIt) {
  const auto world = BuildOrDie(ThinWallLayout());
  EXPECT_TRUE(world->has_octree());
  EXPECT_FALSE(world->octree_built());
  // Exact sonar and collision checks never need it.
  const Pose facing_wall{{45, 50, 50}, 0.0};
  const SonarReading exact = world->CastSonar(facing_wall);
  EXPECT_FALSE(world->CapsuleCollides(facing_wall));
  EXPECT_FALSE(world->octree_built());
  // Octree sonar builds it, once, from threads asking at the same time.
  std::vector<std::thread> threads;
  std::vector<SonarReading> readings(4);
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back(
        [&, t] { readings[t] = world->CastSonar(facing_wall, SonarBackend::kOctree); });
  }
  for (auto& thread : threads) thread.join();
  EXPECT_TRUE(world->octree_built());
  EXPECT_GT(world->octree_leaf_count(), 0u);
  for (const auto& reading : readings) {
    EXPECT_NEAR(reading.nearest, exact.nearest, std::sqrt(3.0));
    EXPECT_EQ(reading.nearest, readings[0].nearest);
  }
  // Without build_octree there is none to build.
  WorldOptions no_octree;
  no_octree.build_octree = false;
  const auto exact_only = BuildOrDie(ThinWallLayout(), no_octree);
  EXPECT_FALSE(exact_only->has_octree());
  EXPECT_EQ(exact_only->octree_leaf_count(), 0u);
  EXPECT_FALSE(exact_only->octree_built());
}

// A layout whose box octree would mark more cells than the budget is refused
// octree sonar before any work (one 5000 x 5000 m box takes > 3 GB at 1 m),
// naming the field; with another back-end it is built without an octree.
TEST(WorldTest, RefusesAnOctreeOverItsBudgetBeforeBuildingIt) {
  Layout wide;
  wide.volume = Box{{0, 0, 0}, {5000, 5000, 200}};
  wide.hunters = {HunterStart{{10, 10, 50}, std::nullopt}};
  wide.evader.start = Vec3(20, 20, 50);
  wide.evader.goal = Vec3(30, 30, 50);
  ObstacleSpec slab;
  slab.box = Box{{100, 100, 0}, {4900, 4900, 200}};
  wide.obstacles = {slab};
  const int64_t points = OctreeSurfacePoints(wide, 1.0);
  EXPECT_GT(points, 2 * 4800LL * 4800LL);  // the slab's top and bottom alone
  // Octree sonar is refused; any other back-end builds the world without
  // an octree, so octree queries fall back to the default back-end.
  WorldOptions octree;
  octree.sonar_backend = SonarBackend::kOctree;
  auto refused = World::Build(wide, octree);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.status().code(), absl::StatusCode::kResourceExhausted);
  EXPECT_EQ(refused.status().message().rfind("obstacles:", 0), 0u) << refused.status();
  auto without = World::Build(wide);
  ASSERT_TRUE(without.ok()) << without.status();
  EXPECT_FALSE((*without)->has_octree());
  EXPECT_EQ((*without)->octree_leaf_count(), 0u);
  const Pose facing{{70, 2500, 100}, 0.0};  // 30 m west of the slab, facing it
  EXPECT_EQ((*without)->CastSonar(facing, SonarBackend::kOctree).nearest,
            (*without)->CastSonar(facing, SonarBackend::kExact).nearest);
  EXPECT_NEAR((*without)->CastSonar(facing).nearest, 30.0, 0.1);  // the nearest ray is 1.5° off
  // A coarser octree fits; so does a world that never builds one.
  WorldOptions coarse;
  coarse.octree_resolution_m = 10.0;
  EXPECT_LE(OctreeSurfacePoints(wide, 10.0), coarse.max_octree_points);
  EXPECT_TRUE(World::Build(wide, coarse).ok());
  WorldOptions no_octree;
  no_octree.build_octree = false;
  EXPECT_TRUE(World::Build(wide, no_octree).ok());
  // The estimate bounds the leaves the octree gets.
  const auto wall = BuildOrDie(ThinWallLayout());
  EXPECT_LE(static_cast<int64_t>(wall->octree_leaf_count()),
            OctreeSurfacePoints(ThinWallLayout(), 1.0));
  WorldOptions tight;
  tight.sonar_backend = SonarBackend::kOctree;
  tight.max_octree_points = OctreeSurfacePoints(ThinWallLayout(), 1.0) - 1;
  EXPECT_EQ(World::Build(ThinWallLayout(), tight).status().code(),
            absl::StatusCode::kResourceExhausted);
}

TEST(WorldTest, RejectsBadOptions) {
  WorldOptions options;
  options.octree_resolution_m = 0;
  auto world = World::Build(ThinWallLayout(), options);
  ASSERT_FALSE(world.ok());
  EXPECT_NE(world.status().message().find("octree_resolution_m"), std::string::npos);
}

// 4096 thin slabs over the whole footprint of a 10 km volume, below the
// vehicles' starts: a box grid at the spacing rule's cells would take ~10 GB.
Layout FullFootprintSlabLayout() {
  Layout layout;
  layout.volume = Box{{0, 0, 0}, {10000, 10000, 400}};
  layout.hunters = {HunterStart{{10, 50, 350}, std::nullopt}};
  layout.evader.start = Vec3(90, 50, 350);
  layout.evader.goal = Vec3(9000, 9000, 350);
  for (int i = 0; i < 4096; ++i) {
    ObstacleSpec slab;
    slab.box = Box{{0, 0, 0.05 * i}, {10000, 10000, 0.05 * i + 0.01}};
    layout.obstacles.push_back(slab);
  }
  return layout;
}

TEST(WorldTest, WhatAWorldHoldsIsCountedAndItsBoxGridIsBounded) {
  const Layout layout = FullFootprintSlabLayout();
  WorldOptions options;
  options.sonar_backend = SonarBackend::kBullet;
  auto world = BuildOrDie(layout, options);
  ASSERT_GT(world->grid_cells(), 0);
  EXPECT_FALSE(world->octree_built());
  // The grid within its budget, the rest a few hundred bytes per box.
  EXPECT_GT(world->memory_bytes(), size_t{4096} * 200);
  EXPECT_LE(world->memory_bytes(), options.max_grid_bytes + size_t{4096} * 4096);
  // A tighter budget: coarser cells, the same sonar.
  WorldOptions tight = options;
  tight.max_grid_bytes = 1 << 20;
  auto coarse = BuildOrDie(layout, tight);
  EXPECT_LT(coarse->grid_cells(), world->grid_cells());
  EXPECT_LT(coarse->memory_bytes(), world->memory_bytes());
  for (double x : {5.0, 2500.0, 9990.0}) {
    // Inside a slab (everything at 0 m) and between two (nothing seen).
    const Pose pose{{x, 4000.0, x < 100 ? 100.005 : 100.02}, 0.7};
    const SonarReading a = world->CastSonar(pose), b = coarse->CastSonar(pose);
    const SonarReading exact = world->CastSonar(pose, SonarBackend::kExact);
    for (int z = 0; z < kSonarZones; ++z) {
      EXPECT_EQ(a.zones[z].distance, exact.zones[z].distance) << x;
      EXPECT_EQ(b.zones[z].distance, exact.zones[z].distance) << x;
    }
  }
  // The octree, once built, is counted too.
  auto small = BuildOrDie(ThinWallLayout());
  const size_t before = small->memory_bytes();
  ASSERT_GT(small->octree_memory_bytes(), 0u);  // builds it
  EXPECT_EQ(small->memory_bytes(), before + small->octree_memory_bytes());
}

}  // namespace
}  // namespace auvhunt::geometry

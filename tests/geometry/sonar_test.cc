// Forward-looking sonar (docs/model.md#sensing-sonar): zones, bearings and
// back-end agreement.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "common/angles.h"
#include "geometry/scenarios.h"
#include "geometry/world.h"

namespace auvhunt::geometry {
namespace {

// One box straight east of a vehicle at (100, 100, 50) heading east.
Layout OneBoxLayout(const Box& box) {
  Layout layout;
  layout.volume = Box{{0, 0, 0}, {200, 200, 100}};
  layout.hunters = {HunterStart{{100, 100, 50}, std::nullopt}};
  layout.evader.start = Vec3(10, 10, 50);
  layout.evader.goal = Vec3(10, 250, 50);
  ObstacleSpec o;
  o.box = box;
  layout.obstacles = {o};
  return layout;
}

TEST(SonarTest, ZoneLayoutAndEmptyReadings) {
  Layout layout = OneBoxLayout(Box{{190, 190, 0}, {199, 199, 100}});
  auto world = *World::Build(layout);
  const SonarReading r = world->CastSonar(Pose{{100, 100, 50}, 0.0});
  for (int k = 0; k < kSonarZones; ++k) {
    // Zone k+1 covers [45 − 15(k+1), 60 − 15(k+1)]: centre 52.5 − 15(k+1).
    EXPECT_NEAR(RadToDeg(r.zones[k].bearing), 52.5 - 15.0 * (k + 1), 1e-9);
    EXPECT_DOUBLE_EQ(r.zones[k].distance, 50.0);
    EXPECT_FALSE(r.zones[k].hit);
  }
  EXPECT_DOUBLE_EQ(r.nearest, 50.0);
}

TEST(SonarTest, WallAheadIsSeenByEveryZoneAtItsNearestRay) {
  // A wall 30 m ahead across the whole fan.
  auto world = *World::Build(OneBoxLayout(Box{{130, 0, 0}, {135, 200, 100}}));
  const SonarReading r = world->CastSonar(Pose{{100, 100, 50}, 0.0});
  for (int k = 0; k < kSonarZones; ++k) {
    ASSERT_TRUE(r.zones[k].hit) << k;
    // The nearest ray of a zone is the one closest to the heading: |β| smallest.
    const double upper = 45.0 - 15.0 * k;
    const double beta_min = k < 3 ? upper - 13.5 : upper - 1.5;
    EXPECT_NEAR(RadToDeg(r.zones[k].bearing), beta_min, 1e-9) << k;
    EXPECT_NEAR(r.zones[k].distance, 30.0 / std::cos(DegToRad(beta_min)), 1e-9) << k;
  }
  EXPECT_NEAR(r.nearest, 30.0 / std::cos(DegToRad(1.5)), 1e-9);
}

TEST(SonarTest, PortForwardObstacleShowsInZoneOneOnly) {
  // A small pillar at bearing +37.5° (zone 1's centre), 20 m away.
  const double b = DegToRad(37.5);
  const Vec3 c(100 + 20 * std::cos(b), 100 + 20 * std::sin(b), 50);
  auto world = *World::Build(OneBoxLayout(Box{c - Vec3(0.5, 0.5, 50), c + Vec3(0.5, 0.5, 50)}));
  const SonarReading r = world->CastSonar(Pose{{100, 100, 50}, 0.0});
  EXPECT_TRUE(r.zones[0].hit);
  EXPECT_NEAR(r.zones[0].distance, 19.5, 0.6);
  for (int k = 1; k < kSonarZones; ++k) EXPECT_FALSE(r.zones[k].hit) << k;
  // Turn the vehicle 75° to the left: the pillar is now at −37.5°, zone 6.
  const SonarReading turned = world->CastSonar(Pose{{100, 100, 50}, DegToRad(75)});
  EXPECT_TRUE(turned.zones[5].hit);
  for (int k = 0; k < 5; ++k) EXPECT_FALSE(turned.zones[k].hit) << k;
}

TEST(SonarTest, SeesOnlyAtItsOwnDepth) {
  // A box below the vehicle's depth is not seen by the horizontal fan.
  auto world = *World::Build(OneBoxLayout(Box{{130, 0, 60}, {135, 200, 100}}));
  EXPECT_FALSE(world->CastSonar(Pose{{100, 100, 50}, 0.0}).zones[2].hit);
  EXPECT_TRUE(world->CastSonar(Pose{{100, 100, 70}, 0.0}).zones[2].hit);
}

// Octree and exact back-ends agree within √3 × resolution on each zone's
// distance at random valid poses of the shipped scenarios. The octree's
// voxels reach up to half a voxel beyond a box, so a ray grazing a corner
// may hit only in the octree; such readings are bounded instead by the
// exact reading against the boxes grown by √3 × resolution.
TEST(SonarTest, OctreeAgreesWithExactOnShippedScenarios) {
  for (const std::string name : {"training", "test-a", "test-b"}) {
    auto layout = LoadScenario(name);
    ASSERT_TRUE(layout.ok()) << layout.status();
    WorldOptions options;
    options.octree_resolution_m = 1.0;
    auto world = *World::Build(*layout, options);
    const double tolerance = std::sqrt(3.0) * options.octree_resolution_m;
    Layout grown_layout = *layout;
    for (auto& o : grown_layout.obstacles) o.box = o.box.Inflated(tolerance);
    WorldOptions exact_only;
    exact_only.build_octree = false;
    auto grown = *World::Build(grown_layout, exact_only);

    std::mt19937 rng(11);
    std::uniform_real_distribution<double> x(5, 495), z(5, 195), psi(-kPi, kPi);
    int compared = 0, hits = 0, within = 0;
    while (compared < 400) {
      const Pose pose{{x(rng), x(rng), z(rng)}, psi(rng)};
      if (world->PointInObstacle(pose.position, 2.0 + tolerance)) continue;
      const SonarReading exact = world->CastSonar(pose, SonarBackend::kExact);
      const SonarReading octree = world->CastSonar(pose, SonarBackend::kOctree);
      const SonarReading outer = grown->CastSonar(pose, SonarBackend::kExact);
      for (int k = 0; k < kSonarZones; ++k) {
        const double d = octree.zones[k].distance;
        EXPECT_LE(d, exact.zones[k].distance + tolerance) << name << " zone " << k + 1;
        EXPECT_GE(d, outer.zones[k].distance - tolerance) << name << " zone " << k + 1;
        within += std::abs(d - exact.zones[k].distance) <= tolerance;
        hits += exact.zones[k].hit;
      }
      ++compared;
    }
    EXPECT_GT(hits, 50) << name << ": too few hits for a meaningful comparison";
    EXPECT_GE(within, 0.99 * compared * kSonarZones) << name;
    std::printf("%s: %d of %d zone readings within %.2f m, %d exact hits\n", name.c_str(), within,
                compared * kSonarZones, tolerance, hits);
  }
}

}  // namespace
}  // namespace auvhunt::geometry

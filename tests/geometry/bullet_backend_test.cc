// The bullet back-end (a Bullet bounding-volume tree over the boxes, then the
// exact back-end's own tests): the same sonar readings and collision
// outcomes as the exact back-end, bit for bit, on the shipped scenarios,
// generated layouts and dense fields of thousands of boxes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "geometry/box_tree.h"
#include "geometry/layout_generator.h"
#include "geometry/obstacle_field.h"
#include "geometry/scenarios.h"
#include "geometry/world.h"

namespace auvhunt::geometry {
namespace {

std::shared_ptr<const World> Build(const Layout& layout, SonarBackend backend) {
  WorldOptions options;
  options.sonar_backend = backend;
  options.build_octree = false;
  auto world = World::Build(layout, options);
  EXPECT_TRUE(world.ok()) << world.status();
  return *world;
}

// Poses spread over the volume, half of them next to an obstacle (where the
// sonar sees something and the capsule may touch).
std::vector<Pose> PosesIn(const Layout& layout, int count, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Pose> poses;
  const Box& v = layout.volume;
  for (int k = 0; k < count; ++k) {
    Vec3 p(v.min.x() + u(rng) * (v.max.x() - v.min.x()),
           v.min.y() + u(rng) * (v.max.y() - v.min.y()),
           v.min.z() + u(rng) * (v.max.z() - v.min.z()));
    if (k % 2 == 1 && !layout.obstacles.empty()) {
      const Box& b = layout.obstacles[rng() % layout.obstacles.size()].box;
      const double reach = 4.0 * u(rng);
      p.x() = std::clamp(p.x(), b.min.x() - reach, b.max.x() + reach);
      p.y() = std::clamp(p.y(), b.min.y() - reach, b.max.y() + reach);
    }
    poses.push_back(Pose{p, -3.2 + 6.4 * u(rng)});
  }
  return poses;
}

void ExpectSameAnswers(const Layout& layout, int poses, const std::string& name) {
  auto exact = Build(layout, SonarBackend::kExact);
  auto bullet = Build(layout, SonarBackend::kBullet);
  ASSERT_EQ(bullet->default_sonar_backend(), SonarBackend::kBullet);
  int hits = 0, collisions = 0;
  for (const Pose& pose : PosesIn(layout, poses, 7)) {
    const SonarReading a = exact->CastSonar(pose);
    const SonarReading b = bullet->CastSonar(pose);
    ASSERT_EQ(a.nearest, b.nearest) << name;
    for (int z = 0; z < kSonarZones; ++z) {
      ASSERT_EQ(a.zones[z].distance, b.zones[z].distance) << name << " zone " << z;
      ASSERT_EQ(a.zones[z].bearing, b.zones[z].bearing) << name;
      ASSERT_EQ(a.zones[z].hit, b.zones[z].hit) << name;
      hits += a.zones[z].hit;
    }
    const bool collides = exact->CapsuleCollides(pose);
    ASSERT_EQ(collides, bullet->CapsuleCollides(pose)) << name;
    collisions += collides;
    ASSERT_EQ(exact->PointInObstacle(pose.position, 1.0),
              bullet->PointInObstacle(pose.position, 1.0));
    const Vec3 dir(std::cos(pose.heading), std::sin(pose.heading), 0.1);
    ASSERT_EQ(exact->CastRay(pose.position, dir.normalized(), 80.0, SonarBackend::kExact),
              bullet->CastRay(pose.position, dir.normalized(), 80.0, SonarBackend::kBullet));
  }
  // The poses did meet obstacles, so the agreement says something.
  EXPECT_GT(hits, poses / 4) << name;
  EXPECT_GT(collisions, 0) << name;
}

TEST(BulletBackendTest, AnswersAsTheExactBackEndOnTheShippedScenarios) {
  for (const std::string& name : ListScenarios()) {
    auto layout = LoadScenario(name);
    ASSERT_TRUE(layout.ok()) << layout.status();
    if (layout->octomap || layout->obstacles.empty()) continue;
    ExpectSameAnswers(*layout, 2000, name);
  }
}

TEST(BulletBackendTest, AnswersAsTheExactBackEndOnGeneratedLayoutsAndDenseFields) {
  for (uint64_t seed : {5000000u, 5000001u, 5000002u}) {
    auto generated = GenerateLayout(seed);
    ASSERT_TRUE(generated.ok()) << generated.status();
    ExpectSameAnswers(generated->layout, 1000, "gen " + std::to_string(seed));
  }
  auto training = LoadScenario("training");
  ASSERT_TRUE(training.ok());
  for (int count : {64, 250, 1024, 4090}) {
    ObstacleFieldConfig field;
    field.count = count;
    auto dense = AddObstacleField(*training, field, 11);
    ASSERT_TRUE(dense.ok()) << dense.status();
    ASSERT_EQ(dense->obstacles.size(), training->obstacles.size() + count);
    ExpectSameAnswers(*dense, 1000, "field " + std::to_string(count));
  }
}

TEST(BulletBackendTest, AutoPicksTheTreeForLargeLayouts) {
  auto training = LoadScenario("training");
  ASSERT_TRUE(training.ok());
  EXPECT_EQ(Build(*training, SonarBackend::kAuto)->default_sonar_backend(), SonarBackend::kExact);
  ObstacleFieldConfig field;
  field.count = kBulletFromObstacles;
  auto dense = AddObstacleField(*training, field, 3);
  ASSERT_TRUE(dense.ok());
  EXPECT_EQ(Build(*dense, SonarBackend::kAuto)->default_sonar_backend(), SonarBackend::kBullet);
  SonarBackend parsed = SonarBackend::kExact;
  EXPECT_TRUE(ParseSonarBackend("bullet", &parsed));
  EXPECT_EQ(parsed, SonarBackend::kBullet);
  EXPECT_TRUE(ParseSonarBackend("", &parsed));
  EXPECT_EQ(parsed, SonarBackend::kAuto);
  EXPECT_FALSE(ParseSonarBackend("telepathy", &parsed));
}

TEST(BulletBackendTest, TheTreeFindsExactlyTheOverlappingBoxes) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(0.0, 100.0);
  std::vector<Box> boxes;
  for (int k = 0; k < 500; ++k) {
    const Vec3 lo(u(rng), u(rng), u(rng));
    boxes.push_back(Box{lo, lo + Vec3(1 + u(rng) / 20, 1 + u(rng) / 20, 1 + u(rng) / 20)});
  }
  const BoxTree tree(boxes);
  EXPECT_EQ(tree.size(), 500);
  std::vector<int> found;
  for (int q = 0; q < 200; ++q) {
    const Vec3 lo(u(rng), u(rng), u(rng));
    const Box query{lo, lo + Vec3(u(rng) / 5, u(rng) / 5, u(rng) / 5)};
    tree.Overlapping(query, &found);
    std::vector<int> expected;
    for (int i = 0; i < 500; ++i) {
      const bool overlap = (boxes[i].min.array() <= query.max.array()).all() &&
                           (query.min.array() <= boxes[i].max.array()).all();
      if (overlap) expected.push_back(i);
    }
    EXPECT_EQ(found, expected);
  }
  // Touching faces count.
  tree.Overlapping(Box{boxes[0].max, boxes[0].max + Vec3(1, 1, 1)}, &found);
  EXPECT_NE(std::find(found.begin(), found.end(), 0), found.end());
}

}  // namespace
}  // namespace auvhunt::geometry

// A .bt map as boxes: every occupied point lies in a box, columns are merged,
// the boxes' sonar agrees with the octree's within the map's resolution,
// and bad maps are clear errors.
#include "geometry/octomap_boxes.h"

#include <gtest/gtest.h>

#include <fstream>

#include "geometry/world.h"
#include "octomap/OcTree.h"

namespace auvhunt::geometry {
namespace {

// A 0.5 m thick wall at x = 50 (y 0–100, z 0–60) and a 4 × 4 m pillar.
std::string WriteMap(const std::string& name) {
  const std::string path = ::testing::TempDir() + "/" + name;
  octomap::OcTree tree(0.5);
  for (double y = 0.25; y < 100; y += 0.5)
    for (double z = 0.25; z < 60; z += 0.5) tree.updateNode(octomap::point3d(50.25, y, z), true);
  for (double x = 70.25; x < 74; x += 0.5)
    for (double y = 20.25; y < 24; y += 0.5)
      for (double z = 0.25; z < 100; z += 0.5) tree.updateNode(octomap::point3d(x, y, z), true);
  tree.updateInnerOccupancy();
  EXPECT_TRUE(tree.writeBinary(path));
  return path;
}

Layout Base() {
  Layout layout;
  layout.volume = Box{{0, 0, 0}, {100, 100, 100}};
  layout.hunters = {HunterStart{{10, 50, 30}, std::nullopt}};
  layout.evader.start = Vec3(90, 50, 30);
  layout.evader.goal = Vec3(90, 150, 30);
  return layout;
}

TEST(OctomapBoxesTest, OccupiedCellsBecomeMergedColumns) {
  const std::string path = WriteMap("two.bt");
  auto boxes = OctomapToBoxes(path);
  ASSERT_TRUE(boxes.ok()) << boxes.status();
  // 200 wall columns of 0.5 m and the pillar's 64, at most, after merging
  // (the octree may have pruned some into bigger cells).
  EXPECT_LE(boxes->size(), 264u);
  EXPECT_GE(boxes->size(), 2u);
  auto inside = [&](const Vec3& p) {
    for (const Box& b : *boxes)
      if (b.Contains(p)) return true;
    return false;
  };
  for (double y = 0.25; y < 100; y += 7.5) EXPECT_TRUE(inside({50.25, y, 30.25})) << y;
  EXPECT_TRUE(inside({72, 22, 90}));
  EXPECT_FALSE(inside({40, 50, 30}));
  EXPECT_FALSE(inside({50.25, 50, 80}));  // above the wall

  Layout map_layout = Base();
  map_layout.octomap = OctomapSpec{path};
  const Layout box_layout = LayoutWithBoxes(Base(), *boxes);
  auto round_trip = ParseLayout(LayoutToJson(box_layout));
  ASSERT_TRUE(round_trip.ok()) << round_trip.status();
  auto from_map = *World::Build(map_layout);
  auto from_boxes = *World::Build(*round_trip);
  for (double y : {10.0, 30.0, 50.0, 70.0}) {
    const Pose pose{{20, y, 30}, 0.0};
    EXPECT_NEAR(from_boxes->CastSonar(pose).nearest, from_map->CastSonar(pose).nearest, 1.0) << y;
  }
  EXPECT_TRUE(from_boxes->CapsuleCollides(Pose{{49.0, 50, 30}, 0.0}));
  EXPECT_FALSE(from_boxes->CapsuleCollides(Pose{{40.0, 50, 30}, 0.0}));
}

TEST(OctomapBoxesTest, BadMapsAreClearErrors) {
  auto missing = OctomapToBoxes(::testing::TempDir() + "/no-such.bt");
  EXPECT_EQ(missing.status().code(), absl::StatusCode::kNotFound) << missing.status();
  const std::string text = ::testing::TempDir() + "/not-a-map.bt";
  std::ofstream(text) << "# not an octomap\n";
  auto garbage = OctomapToBoxes(text);
  EXPECT_EQ(garbage.status().code(), absl::StatusCode::kInvalidArgument) << garbage.status();
  OctomapBoxOptions few;
  few.max_boxes = 10;
  auto too_many = OctomapToBoxes(WriteMap("many.bt"), few);
  EXPECT_EQ(too_many.status().code(), absl::StatusCode::kResourceExhausted) << too_many.status();
  EXPECT_NE(too_many.status().message().find("more than 10 boxes"), std::string::npos);
}

}  // namespace
}  // namespace auvhunt::geometry

// The shipped scenarios (docs/model.md#world-and-obstacles).
#include "geometry/scenarios.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "geometry/layout_generator.h"
#include "geometry/world.h"

namespace auvhunt::geometry {
namespace {

TEST(ScenariosTest, ShipsThePaperScenarios) {
  const auto names = ListScenarios();
  for (const char* n : {"training", "test-a", "test-b", "test-a-current"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
    auto layout = LoadScenario(n);
    ASSERT_TRUE(layout.ok()) << layout.status();
    EXPECT_EQ(layout->hunters.size(), 6u);
    EXPECT_EQ(layout->obstacles.size(), 6u);
    EXPECT_EQ(layout->evader.start, Vec3(350, 55, 65));
    EXPECT_TRUE(World::Build(*layout).ok());
  }
}

// Every shipped layout, and generated ones, builds within the default octree
// budget (WorldOptions.max_octree_points).
TEST(ScenariosTest, EveryShippedLayoutFitsTheOctreeBudget) {
  const WorldOptions defaults;
  for (const auto& name : ListScenarios()) {
    auto layout = LoadScenario(name);
    ASSERT_TRUE(layout.ok()) << name << ": " << layout.status();
    EXPECT_LE(OctreeSurfacePoints(*layout, defaults.octree_resolution_m),
              defaults.max_octree_points)
        << name;
  }
  auto suite = LoadLayoutSet("gen:5000000:20");
  ASSERT_TRUE(suite.ok()) << suite.status();
  for (const auto& layout : *suite) {
    EXPECT_LE(OctreeSurfacePoints(layout, defaults.octree_resolution_m), defaults.max_octree_points)
        << layout.name;
  }
}

TEST(ScenariosTest, PaperFacts) {
  auto training = *LoadScenario("training");
  EXPECT_NEAR(training.obstacles[0].box.Size().x(), 76.63, 0.005);
  EXPECT_NEAR(training.obstacles[0].box.Size().y(), 22.99, 0.005);
  // test-b: hunter F starts 41.2 m from the evader.
  auto test_b = *LoadScenario("test-b");
  EXPECT_NEAR((test_b.hunters[5].pos - test_b.evader.start).norm(), 41.2, 0.05);
  // test-a-current carries the paper current.
  auto current = *LoadScenario("test-a-current");
  ASSERT_TRUE(current.current.has_value());
  EXPECT_DOUBLE_EQ(current.current->speed, 0.5);
  EXPECT_EQ(current.current->preset, "paper_current");
  EXPECT_FALSE(LoadScenario("test-a")->current.has_value());
}

TEST(ScenariosTest, UnknownNameIsNotFoundAndListsKnown) {
  auto layout = LoadScenario("trainign");
  ASSERT_FALSE(layout.ok());
  EXPECT_EQ(layout.status().code(), absl::StatusCode::kNotFound);
  EXPECT_NE(layout.status().message().find("training"), std::string::npos);
}

TEST(ScenariosTest, LayoutSetsAreGeneratedFoldersOrOneScenario) {
  auto generated = LoadLayoutSet("gen:3000000:3");
  ASSERT_TRUE(generated.ok()) << generated.status();
  ASSERT_EQ(generated->size(), 3u);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(LayoutToJson((*generated)[k]), LayoutToJson(GenerateLayout(3000000 + k)->layout));
  }
  auto one = LoadLayoutSet("test-b");
  ASSERT_TRUE(one.ok());
  ASSERT_EQ(one->size(), 1u);
  EXPECT_EQ(one->front().name, "test-b");

  // A folder: its *.json sorted by name, other files ignored.
  const std::string folder = ::testing::TempDir() + "/layout-set";
  std::filesystem::remove_all(folder);
  std::filesystem::create_directories(folder);
  std::ofstream(folder + "/b.json") << LayoutToJson((*generated)[1]);
  std::ofstream(folder + "/a.json") << LayoutToJson((*generated)[0]);
  std::ofstream(folder + "/notes.txt") << "not a layout";
  auto from_folder = LoadLayoutSet(folder);
  ASSERT_TRUE(from_folder.ok()) << from_folder.status();
  ASSERT_EQ(from_folder->size(), 2u);
  EXPECT_EQ((*from_folder)[0].name, (*generated)[0].name);
  EXPECT_EQ((*from_folder)[1].name, (*generated)[1].name);

  // Layouts a batch cannot share are refused, naming the field.
  Layout longer = (*generated)[2];
  longer.max_steps = 600;
  std::ofstream(folder + "/c.json") << LayoutToJson(longer);
  auto mixed = LoadLayoutSet(folder);
  EXPECT_EQ(mixed.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(mixed.status().message().find("max_steps differs"), std::string::npos)
      << mixed.status();
}

TEST(ScenariosTest, BadLayoutSetNamesSayWhatIsWrong) {
  const std::pair<std::string, std::string> cases[] = {
      {"gen:", "is not gen:SEED:COUNT"},
      {"gen:abc:3", "is not gen:SEED:COUNT"},
      {"gen:-5:3", "is not gen:SEED:COUNT"},
      {"gen:5:3:1", "is not gen:SEED:COUNT"},
      {"gen:5:0", "COUNT must be in [1, 10000], got 0"},
      {"gen:5:10001", "COUNT must be in [1, 10000], got 10001"},
      {"gen:18446744073709551615:2", "SEED + COUNT overflows"},
  };
  for (const auto& [name, message] : cases) {
    auto set = LoadLayoutSet(name);
    EXPECT_EQ(set.status().code(), absl::StatusCode::kInvalidArgument) << name;
    EXPECT_EQ(set.status().message().rfind("scenario: ", 0), 0u) << set.status();
    EXPECT_NE(set.status().message().find(message), std::string::npos) << set.status();
  }
  const std::string empty = ::testing::TempDir() + "/empty-layout-set";
  std::filesystem::create_directories(empty);
  EXPECT_NE(LoadLayoutSet(empty).status().message().find("holds no *.json layout"),
            std::string::npos);
}

}  // namespace
}  // namespace auvhunt::geometry

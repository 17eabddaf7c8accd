// The shipped scenarios (SPEC §2).
#include "geometry/scenarios.h"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace auvhunt::geometry

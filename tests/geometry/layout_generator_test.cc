// Generated layouts (docs/layouts.md#generated-layouts): the same files for the
// same seed on any machine, every one valid, within its ratio bound and its
// sampling rules, and a clear error when the bound cannot be met.
#include "geometry/layout_generator.h"

#include <gtest/gtest.h>

#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include "geometry/world.h"

namespace auvhunt::geometry {
namespace {

double Horizontal(const Vec3& a, const Vec3& b) { return std::hypot(a.x() - b.x(), a.y() - b.y()); }

TEST(LayoutGeneratorTest, ASeedGivesTheSameFileOnEveryMachine) {
  auto layout = GenerateLayout(3000000);
  ASSERT_TRUE(layout.ok()) << layout.status();
  // Written by `auvhunt layout generate --seed 3000000 --out tests/geometry/testdata`.
  std::ifstream golden(std::string(AUVHUNT_TEST_DATA_DIR) + "/gen-3000000.json");
  ASSERT_TRUE(golden.good());
  std::stringstream text;
  text << golden.rdbuf();
  EXPECT_EQ(LayoutToJson(layout->layout) + "\n", text.str());
  EXPECT_EQ(LayoutToJson(GenerateLayout(3000000)->layout), LayoutToJson(layout->layout));
}

TEST(LayoutGeneratorTest, EveryLayoutValidatesAndKeepsItsRules) {
  std::set<std::string> distinct;
  for (uint64_t seed = 3000000; seed < 3000040; ++seed) {
    auto generated = GenerateLayout(seed);
    ASSERT_TRUE(generated.ok()) << seed << ": " << generated.status();
    const Layout& layout = generated->layout;
    const std::string json = LayoutToJson(layout);
    distinct.insert(json);
    auto parsed = ParseLayout(json);
    ASSERT_TRUE(parsed.ok()) << seed << ": " << parsed.status();
    EXPECT_TRUE(World::Build(layout).ok()) << seed;
    EXPECT_LE(generated->reach.ratio, 0.45) << seed;
    EXPECT_DOUBLE_EQ(ComputeReachRatio(*parsed).ratio, generated->reach.ratio) << seed;
    EXPECT_NE(layout.name.find("reach-"), std::string::npos) << layout.name;

    ASSERT_EQ(layout.hunters.size(), 6u);
    ASSERT_EQ(layout.obstacles.size(), 6u);
    EXPECT_FALSE(layout.current.has_value());
    const Vec3& evader = layout.evader.start;
    EXPECT_GE(Horizontal(layout.evader.goal, evader), 230.0);
    const bool outside_x = layout.evader.goal.x() == -5.0 || layout.evader.goal.x() == 505.0;
    const bool outside_y = layout.evader.goal.y() == -5.0 || layout.evader.goal.y() == 505.0;
    EXPECT_TRUE(outside_x != outside_y) << seed;
    for (size_t i = 0; i < layout.hunters.size(); ++i) {
      EXPECT_GE(Horizontal(layout.hunters[i].pos, evader), 120.0);
      for (size_t k = 0; k < i; ++k) {
        EXPECT_GE((layout.hunters[i].pos - layout.hunters[k].pos).norm(), 40.0);
      }
    }
    for (size_t j = 0; j < layout.obstacles.size(); ++j) {
      const Vec3 centre(layout.obstacles[j].rect[0], layout.obstacles[j].rect[1], 0);
      EXPECT_GE(Horizontal(centre, evader), 60.0);
      for (const auto& h : layout.hunters) EXPECT_GE(Horizontal(centre, h.pos), 50.0);
      for (size_t k = 0; k < j; ++k) {
        EXPECT_GE(
            Horizontal(centre, Vec3(layout.obstacles[k].rect[0], layout.obstacles[k].rect[1], 0)),
            70.0);
      }
    }
  }
  EXPECT_EQ(distinct.size(), 40u);
}

TEST(LayoutGeneratorTest, ConfigChangesWhatIsDrawn) {
  LayoutGeneratorConfig config;
  config.hunters = 3;
  config.obstacles = 0;
  config.current = "paper_current";
  config.max_reach_ratio = 0.3;
  auto generated = GenerateLayout(3000000, config);
  ASSERT_TRUE(generated.ok()) << generated.status();
  EXPECT_EQ(generated->layout.hunters.size(), 3u);
  EXPECT_TRUE(generated->layout.obstacles.empty());
  ASSERT_TRUE(generated->layout.current.has_value());
  EXPECT_EQ(generated->layout.current->preset, "paper_current");
  EXPECT_LE(generated->reach.ratio, 0.3);
}

TEST(LayoutGeneratorTest, AnImpossibleBoundGivesUpWithAClearError) {
  LayoutGeneratorConfig config;
  config.max_reach_ratio = 0.01;
  config.max_tries = 500;
  auto generated = GenerateLayout(3000000, config);
  ASSERT_EQ(generated.status().code(), absl::StatusCode::kResourceExhausted);
  EXPECT_NE(generated.status().message().find("max_reach_ratio"), std::string::npos);
  EXPECT_NE(generated.status().message().find("500 tries"), std::string::npos);
}

TEST(LayoutGeneratorTest, BadConfigNamesTheField) {
  auto with = [](auto change) {
    LayoutGeneratorConfig config;
    change(config);
    return config;
  };
  const std::pair<LayoutGeneratorConfig, std::string> cases[] = {
      {with([](auto& c) { c.hunters = 0; }), "hunters"},
      {with([](auto& c) { c.obstacles = -1; }), "obstacles"},
      {with([](auto& c) { c.max_reach_ratio = 0; }), "max_reach_ratio"},
      {with([](auto& c) { c.max_reach_ratio = 1.5; }), "max_reach_ratio"},
      {with([](auto& c) { c.current = "gulf"; }), "current"},
      {with([](auto& c) { c.max_tries = 0; }), "max_tries"},
  };
  for (const auto& [config, field] : cases) {
    auto generated = GenerateLayout(1, config);
    EXPECT_EQ(generated.status().code(), absl::StatusCode::kInvalidArgument) << field;
    EXPECT_EQ(generated.status().message().rfind(field, 0), 0u) << generated.status();
  }
}

}  // namespace
}  // namespace auvhunt::geometry

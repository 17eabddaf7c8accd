// The capture curriculum's ladder: promotion, the replay share, its state's
// round trip, and ladder files refused by field.
#include "learner/curriculum.h"

#include <gtest/gtest.h>

#include <string>

namespace auvhunt::learner {
namespace {

CurriculumConfig Small() {
  CurriculumConfig c = DefaultCaptureLadder();
  c.window = 10;
  c.promote_at = 0.8;
  c.replay = 0.25;
  return c;
}

TEST(CurriculumTest, DefaultLadderEndsAtTheScenariosRule) {
  const CurriculumConfig c = DefaultCaptureLadder();
  ASSERT_EQ(c.levels.size(), 6u);
  EXPECT_TRUE(c.Validate().ok());
  EXPECT_EQ(c.levels[0].hunters_required, 1);
  EXPECT_FALSE(c.levels[0].gap_rule);
  EXPECT_DOUBLE_EQ(c.levels[0].start_scale, 0.3);
  EXPECT_DOUBLE_EQ(*c.levels[3].max_gap_deg, 180);
  EXPECT_TRUE(c.levels.back().IsDefault());
}

TEST(CurriculumTest, PromotesAtTheShareOverAFullWindowAndClearsIt) {
  Curriculum c(Small(), 1);
  for (int i = 0; i < 9; ++i) EXPECT_FALSE(c.Record(0, i < 7));  // the window is not full
  EXPECT_EQ(c.level(), 0);
  EXPECT_TRUE(c.Record(0, true));  // 8 of 10: 80 %
  EXPECT_EQ(c.level(), 1);
  EXPECT_EQ(c.window_size(), 0);
  // Episodes at other levels do not count.
  for (int i = 0; i < 20; ++i) EXPECT_FALSE(c.Record(0, true));
  EXPECT_EQ(c.window_size(), 0);
  for (int i = 0; i < 10; ++i) c.Record(1, i < 7);  // 7 of 10: below 80 %
  EXPECT_EQ(c.level(), 1);
}

TEST(CurriculumTest, ReplaysEarlierLevelsAtItsShare) {
  Curriculum c(Small(), 2);
  for (int i = 0; i < 30 && c.level() < 3; ++i) c.Record(c.level(), true);
  while (c.level() < 3) c.Record(c.level(), true);
  int earlier = 0, n = 20000;
  for (int i = 0; i < n; ++i) {
    const int level = c.Choose();
    EXPECT_LE(level, 3);
    earlier += level < 3;
  }
  EXPECT_NEAR(static_cast<double>(earlier) / n, 0.25, 0.02);
}

TEST(CurriculumTest, StateRoundTripsAndRefusesAnotherLadder) {
  Curriculum c(Small(), 3);
  for (int i = 0; i < 10; ++i) c.Record(0, true);
  c.Record(1, true);
  c.Record(1, false);
  const std::string state = c.SaveState();
  Curriculum back(Small(), 99);
  ASSERT_TRUE(back.RestoreState(state).ok());
  EXPECT_EQ(back.level(), 1);
  EXPECT_EQ(back.window_size(), 2);
  EXPECT_EQ(back.window_successes(), 1);
  for (int i = 0; i < 50; ++i) EXPECT_EQ(back.Choose(), c.Choose());
  CurriculumConfig other = Small();
  other.window = 11;
  Curriculum different(other, 3);
  EXPECT_FALSE(different.RestoreState(state).ok());
}

TEST(CurriculumTest, LadderFilesRoundTripAndBadOnesAreRefusedByField) {
  auto parsed = ParseCurriculum(CurriculumToJson(DefaultCaptureLadder()), "x.json");
  ASSERT_TRUE(parsed.ok()) << parsed.status();
  EXPECT_EQ(parsed->name, "x.json");
  parsed->name = "capture";
  EXPECT_EQ(CurriculumToJson(*parsed), CurriculumToJson(DefaultCaptureLadder()));
  auto bad = [](const std::string& text) {
    auto c = ParseCurriculum(text, "ladder.json");
    EXPECT_FALSE(c.ok());
    return std::string(c.status().message());
  };
  EXPECT_NE(bad(R"({"levels": [{"start_scale": 0}]})").find("levels[0].start_scale"),
            std::string::npos);
  EXPECT_NE(
      bad(R"({"levels": [{}, {"hunters_required": 1.5}]})").find("levels[1].hunters_required"),
      std::string::npos);
  EXPECT_NE(bad(R"({"levels": [{"radius": 3}]})").find("levels[0].radius: unknown field"),
            std::string::npos);
  EXPECT_NE(bad(R"({"levels": [{}], "promote_at": 0})").find("promote_at"), std::string::npos);
  EXPECT_NE(bad(R"({"levels": []})").find("levels"), std::string::npos);
  EXPECT_NE(bad(R"({"levels": [{}],})").find("ladder.json"), std::string::npos);
  EXPECT_FALSE(LoadCurriculum("/nonexistent/ladder.json").ok());
  EXPECT_TRUE(LoadCurriculum("capture").ok());
}

}  // namespace
}  // namespace auvhunt::learner

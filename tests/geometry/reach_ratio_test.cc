// The reach ratio (docs/layouts.md#reach-ratio-how-hard-a-layout-is): the
// shipped layouts' difficulty, a layout the hunters cannot reach, and times
// worked out by hand.
#include "geometry/reach_ratio.h"

#include <gtest/gtest.h>

#include "geometry/scenarios.h"

namespace auvhunt::geometry {
namespace {

// One hunter, an empty box, the evader running along +y from (250, 250, 100).
Layout StraightRun(const Vec3& hunter) {
  Layout layout;
  layout.hunters.push_back(HunterStart{hunter, std::nullopt});
  layout.evader.start = Vec3(250, 250, 100);
  layout.evader.goal = Vec3(250, 505, 100);
  return layout;
}

TEST(ReachRatioTest, TheShippedPaperLayoutsSitAtAThirdOfTheEscapeTime) {
  for (const char* name : {"training", "test-a", "test-a-current", "test-b"}) {
    auto layout = LoadScenario(name);
    ASSERT_TRUE(layout.ok()) << layout.status();
    const ReachReport reach = ComputeReachRatio(*layout);
    EXPECT_GE(reach.ratio, 0.28) << name;
    EXPECT_LE(reach.ratio, 0.37) << name;
    EXPECT_FALSE(reach.unreachable()) << name;
    ASSERT_EQ(reach.hunter_times_s.size(), 6u);
  }
}

TEST(ReachRatioTest, EscapeTimeIsWhenTheCourseLeavesTheXYFaces) {
  const ReachReport reach = ComputeReachRatio(StraightRun(Vec3(250, 300, 100)));
  // 250 m to y = 500 at 4 kn.
  EXPECT_NEAR(reach.escape_time_s, 250.0 / (4.0 * kKnot), 1e-9);
  // A goal inside the volume: the episode's length.
  Layout inside = StraightRun(Vec3(250, 300, 100));
  inside.evader.goal = Vec3(250, 400, 100);
  EXPECT_DOUBLE_EQ(ComputeReachRatio(inside).escape_time_s, 500.0);
}

TEST(ReachRatioTest, AHunterAheadMeetsTheCourseWhenTheClosingDistanceIsCovered) {
  // 140 m ahead on the course: the gap closes at u + v, and 100 m must go.
  const ReachReport reach = ComputeReachRatio(StraightRun(Vec3(250, 390, 100)));
  const double closing = 5.0 * kKnot + 4.0 * kKnot;
  const double exact = 100.0 / closing;
  EXPECT_GE(reach.hunter_times_s[0], exact);
  EXPECT_LT(reach.hunter_times_s[0], exact + 0.5);
  EXPECT_NEAR(reach.ratio, reach.hunter_times_s[0] / reach.escape_time_s, 1e-12);
  // Already within the radius at the start: t = 0.
  EXPECT_EQ(ComputeReachRatio(StraightRun(Vec3(250, 280, 100))).ratio, 0.0);
}

TEST(ReachRatioTest, HuntersBehindAFastEvaderCannotReachItsCourse) {
  // 230 m behind, 1 kn faster: 190 m to close at 0.51 m/s, 121 s to escape.
  Layout behind = StraightRun(Vec3(250, 20, 100));
  behind.hunters.push_back(HunterStart{Vec3(260, 270, 100), std::nullopt});
  const ReachReport reach = ComputeReachRatio(behind);
  EXPECT_TRUE(reach.unreachable());
  EXPECT_DOUBLE_EQ(reach.ratio, 1.0);
  EXPECT_EQ(reach.slowest_hunter, 0);
  EXPECT_DOUBLE_EQ(reach.hunter_times_s[0], reach.escape_time_s);
  EXPECT_DOUBLE_EQ(reach.hunter_times_s[1], 0.0);
}

TEST(ReachRatioTest, DepthIsCoveredAtHeaveSpeedAlongsideSurge) {
  // Straight below the start by 130 m: surge covers nothing, heave 90 m.
  Layout deep = StraightRun(Vec3(250, 250, 100));
  deep.evader.goal = Vec3(250, 250.001, 170);  // a goal inside: the evader stops at once
  deep.evader.start = Vec3(250, 250, 170);
  deep.hunters[0].pos = Vec3(250, 250, 40);
  const ReachReport reach = ComputeReachRatio(deep);
  const double exact = 90.0 / (2.0 * kKnot);
  EXPECT_GE(reach.hunter_times_s[0], exact);
  EXPECT_LT(reach.hunter_times_s[0], exact + 0.5);
}

}  // namespace
}  // namespace auvhunt::geometry

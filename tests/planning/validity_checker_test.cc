// The validity checker: the exact and FCL back-ends agree, margins and
// keep-out spheres are honoured, and motions through a wall are rejected.
#include "planning/validity_checker.h"

#include <gtest/gtest.h>

#include <random>

#include "geometry/scenarios.h"

namespace auvhunt::planning {
namespace {

std::shared_ptr<const geometry::World> Training() {
  return *geometry::World::Build(*geometry::LoadScenario("training"));
}

TEST(ValidityCheckerTest, ExactAndFclGiveTheSameAnswers) {
  auto world = Training();
  ValidityConfig exact_config, fcl_config;
  fcl_config.backend = ValidityBackend::kFcl;
  ValidityChecker exact(*world, exact_config), fcl(*world, fcl_config);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> xy(0.0, 500.0), z(0.0, 200.0);
  int invalid = 0;
  for (int i = 0; i < 20000; ++i) {
    const Vec3 p(xy(rng), xy(rng), z(rng));
    ASSERT_EQ(exact.IsValid(p), fcl.IsValid(p)) << p.transpose();
    invalid += !exact.IsValid(p);
  }
  EXPECT_GT(invalid, 1000);  // the sample does reach obstacles and margins
}

TEST(ValidityCheckerTest, InflatesObstaclesByTheCapsuleAndClearance) {
  auto world = Training();
  ValidityChecker checker(*world);
  const double inflation = checker.inflation_m();
  EXPECT_DOUBLE_EQ(inflation, 1.0 + 1.0 + checker.config().clearance_m);
  // W1 of training: centre (160, 200), 76.63 × 22.99 m.
  const double face = 200.0 + 22.99 / 2;
  EXPECT_FALSE(checker.IsValid(Vec3(160.0, face + inflation - 0.1, 100.0)));
  EXPECT_TRUE(checker.IsValid(Vec3(160.0, face + inflation + 0.1, 100.0)));
  EXPECT_FALSE(checker.IsValid(Vec3(160.0, 200.0, 100.0)));
}

TEST(ValidityCheckerTest, VolumeMarginsAndNaN) {
  auto world = Training();
  ValidityChecker checker(*world);
  EXPECT_FALSE(checker.IsValid(Vec3(2.0, 250.0, 100.0)));
  EXPECT_FALSE(checker.IsValid(Vec3(250.0, 498.0, 100.0)));
  EXPECT_FALSE(checker.IsValid(Vec3(250.0, 450.0, 199.0)));
  EXPECT_FALSE(checker.IsValid(Vec3(std::nan(""), 450.0, 100.0)));
  EXPECT_TRUE(checker.IsValid(Vec3(250.0, 450.0, 100.0)));
}

TEST(ValidityCheckerTest, KeepOutSpheres) {
  auto world = Training();
  ValidityChecker checker(*world);
  const std::vector<KeepOut> keep_out = {{Vec3(250.0, 450.0, 100.0), 10.0}};
  EXPECT_FALSE(checker.IsValid(Vec3(255.0, 450.0, 100.0), &keep_out));
  EXPECT_TRUE(checker.IsValid(Vec3(265.0, 450.0, 100.0), &keep_out));
  EXPECT_FALSE(
      checker.MotionValid(Vec3(230.0, 450.0, 100.0), Vec3(270.0, 450.0, 100.0), &keep_out));
}

TEST(ValidityCheckerTest, MotionThroughAWallIsInvalid) {
  auto world = Training();
  ValidityChecker checker(*world);
  EXPECT_FALSE(checker.MotionValid(Vec3(160.0, 170.0, 100.0), Vec3(160.0, 230.0, 100.0)));
  EXPECT_TRUE(checker.MotionValid(Vec3(100.0, 150.0, 100.0), Vec3(200.0, 150.0, 100.0)));
}

}  // namespace
}  // namespace auvhunt::planning

namespace auvhunt::planning {
namespace {

// The OMPL hunters plan against the obstacles where they are at plan time:
// on test-a-moving, a point the moving obstacle 0 reaches is free at t = 0
// and blocked once the checker is set to the time it is there, on both
// back-ends.
TEST(ValidityCheckerTest, MovingObstaclesAreCheckedWhereTheyAreAtTheSetTime) {
  auto world = *geometry::World::Build(*geometry::LoadScenario("test-a-moving"));
  ASSERT_TRUE(world->has_moving_obstacles());
  const Vec3 reached(300, 200, 50);  // obstacle 0 runs from x = 200 to 320 at 1 m/s
  for (ValidityBackend backend : {ValidityBackend::kExact, ValidityBackend::kFcl}) {
    ValidityConfig config;
    config.backend = backend;
    ValidityChecker checker(*world, config);
    EXPECT_TRUE(checker.IsFree(reached));
    checker.SetObstacleTime(100.0);
    EXPECT_FALSE(checker.IsFree(reached));
    EXPECT_EQ(checker.boxes()[0].Center().x(), 300.0);
    EXPECT_FALSE(checker.MotionValid({300, 150, 50}, {300, 250, 50}));
    checker.SetObstacleTime(240.0);  // back at x = 200
    EXPECT_TRUE(checker.IsFree(reached));
  }
}

}  // namespace
}  // namespace auvhunt::planning

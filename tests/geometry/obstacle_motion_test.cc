// Moving obstacles (docs/layouts.md, "Moving obstacles"): the motion block's
// validation, the closed forms of the motions, and every World query seeing
// an obstacle where it is at the query's time, on every back-end.
#include "geometry/obstacle_motion.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "common/angles.h"
#include "geometry/layout.h"
#include "geometry/obstacle_field.h"
#include "geometry/sonar.h"
#include "geometry/world.h"

namespace auvhunt::geometry {
namespace {

// A layout whose first obstacle (the box x 100–110, y 40–60, full depth)
// has `motion`; `extra` adds top-level fields.
std::string LayoutWith(const std::string& motion, const std::string& extra = "") {
  return R"({"volume": {"min": [0, 0, 0], "max": [300, 100, 50]},
             "hunters": [[20, 50, 25]],
             "evader": {"start": [250, 50, 25], "goal": [250, 200, 25]},
             "obstacles": [{"box": {"min": [100, 40, 0], "max": [110, 60, 50]},
                            "motion": )" +
         motion + R"(}, {"rect": [200, 20, 10, 1]}])" + extra + "}";
}

std::string ErrorOf(const std::string& motion, const std::string& extra = "") {
  auto layout = ParseLayout(LayoutWith(motion, extra));
  EXPECT_FALSE(layout.ok()) << motion;
  if (layout.ok()) return "";
  EXPECT_EQ(layout.status().code(), absl::StatusCode::kInvalidArgument);
  return std::string(layout.status().message());
}

TEST(ObstacleMotionTest, EveryKindParsesAndRoundTrips) {
  for (const std::string motion :
       {R"({"velocity": [-1.5, 0, 0]})",
        R"({"path": [[105, 50], [105, 80], [60, 80]], "speed": 2})",
        R"({"path": [[105, 50], [150, 50]], "speed": 0.5, "loop": false})",
        R"({"drift": "current"})"}) {
    auto layout = ParseLayout(LayoutWith(motion, R"(, "current": {"speed": 0.4})"));
    ASSERT_TRUE(layout.ok()) << motion << ": " << layout.status();
    EXPECT_TRUE(layout->obstacles[0].moving());
    EXPECT_FALSE(layout->obstacles[1].moving());
    auto again = ParseLayout(LayoutToJson(*layout));
    ASSERT_TRUE(again.ok()) << again.status();
    EXPECT_EQ(LayoutToJson(*again), LayoutToJson(*layout));
    for (double t : {0.0, 7.3, 140.0}) {
      EXPECT_EQ(ObstacleDisplacement(again->obstacles[0], *again, t),
                ObstacleDisplacement(layout->obstacles[0], *layout, t));
    }
  }
}

TEST(ObstacleMotionTest, BadMotionsNameTheField) {
  EXPECT_EQ(ErrorOf(R"({"velocity": [100, 0, 0]})"),
            "obstacles[0].motion.velocity: 100 m/s is over the limit of 10 m/s");
  EXPECT_EQ(ErrorOf(R"({"path": [[105, 50]], "speed": 1})"),
            "obstacles[0].motion.path: needs at least 2 points, got 1");
  EXPECT_EQ(ErrorOf(R"({"spin": 3})").rfind("obstacles[0].motion.spin: unknown key", 0), 0u);
  EXPECT_EQ(ErrorOf(R"({})"),
            "obstacles[0].motion: needs exactly one of \"velocity\", \"path\" or \"drift\"");
  EXPECT_EQ(ErrorOf(R"({"velocity": [1, 0, 0], "drift": "current"})"),
            "obstacles[0].motion: needs exactly one of \"velocity\", \"path\" or \"drift\"");
  EXPECT_EQ(ErrorOf(R"({"path": [[0, 0], [105, 80]], "speed": 1})"),
            "obstacles[0].motion.path[0]: must be the obstacle's centre [105, 50]");
  EXPECT_EQ(ErrorOf(R"({"path": [[105, 50], [105, 80], [105, 500]], "speed": 1})"),
            "obstacles[0].motion.path[2]: the obstacle centred at [105, 500] lies outside the "
            "volume");
  EXPECT_EQ(ErrorOf(R"({"path": [[105, 50], [-6, 50]], "speed": 1})"),
            "obstacles[0].motion.path[1]: the obstacle centred at [-6, 50] lies outside the "
            "volume");
  EXPECT_EQ(ErrorOf(R"({"path": [[105, 50], [105, 50]], "speed": 1})"),
            "obstacles[0].motion.path: every point is the first: the path has no length");
  EXPECT_EQ(ErrorOf(R"({"path": [[105, 50], [105, 80]]})"),
            "obstacles[0].motion.speed: required with \"path\"");
  EXPECT_EQ(ErrorOf(R"({"path": [[105, 50], [105, 80]], "speed": 0})"),
            "obstacles[0].motion.speed: must be > 0");
  EXPECT_EQ(ErrorOf(R"({"path": [[105, 50], [105, 80]], "speed": 1e9})"),
            "obstacles[0].motion.speed: 1e+09 m/s is over the limit of 10 m/s");
  EXPECT_EQ(ErrorOf(R"({"path": [[105, 50], [105, 80]], "speed": 1, "loop": 1})"),
            "obstacles[0].motion.loop: must be a boolean");
  EXPECT_EQ(ErrorOf(R"({"path": [[105, 50], [105]], "speed": 1})"),
            "obstacles[0].motion.path[1]: must be [x, y] (2 numbers)");
  EXPECT_EQ(ErrorOf(R"({"velocity": [1, 0, 0], "speed": 1})"),
            "obstacles[0].motion.speed: only with \"path\"");
  EXPECT_EQ(ErrorOf(R"({"drift": "wind"})"),
            "obstacles[0].motion.drift: must be \"current\" (the layout's water current)");
  EXPECT_EQ(ErrorOf(R"({"drift": "current"})"),
            "obstacles[0].motion.drift: the layout has no \"current\" to drift with");
  EXPECT_EQ(ErrorOf(R"("fast")").rfind("obstacles[0].motion: must be an object", 0), 0u);
  // NaN is not JSON: the parser's error names the field it stopped in.
  EXPECT_EQ(ErrorOf(R"({"velocity": [NaN, 0, 0]})").rfind("obstacles[0].motion.velocity", 0), 0u);
}

TEST(ObstacleMotionTest, MotionsFollowTheirClosedForms) {
  auto layout = ParseLayout(
      LayoutWith(R"({"path": [[105, 50], [105, 80], [65, 80]], "speed": 2})",
                 R"(, "current": {"speed": 0.5, "direction": [0, 1, 0], "period": 100})"));
  ASSERT_TRUE(layout.ok()) << layout.status();
  const ObstacleSpec& o = layout->obstacles[0];
  // Closed loop: 30 m up, 40 m left, 50 m back: 120 m at 2 m/s = 60 s.
  EXPECT_TRUE(ObstacleDisplacement(o, *layout, 0).isZero());
  EXPECT_TRUE(ObstacleDisplacement(o, *layout, 10).isApprox(Vec3(0, 20, 0)));
  EXPECT_TRUE(ObstacleDisplacement(o, *layout, 25).isApprox(Vec3(-20, 30, 0)));
  EXPECT_TRUE(ObstacleDisplacement(o, *layout, 60).norm() < 1e-9);
  EXPECT_TRUE(ObstacleDisplacement(o, *layout, 70).isApprox(Vec3(0, 20, 0)));
  const Box at25 = ObstacleBoxAt(o, *layout, 25);
  EXPECT_TRUE(at25.min.isApprox(Vec3(80, 70, 0)));
  EXPECT_TRUE(at25.max.isApprox(Vec3(90, 90, 50)));

  ObstacleSpec patrol = o;
  patrol.motion.loop = false;  // back and forth: 70 m out, 70 m back
  EXPECT_TRUE(ObstacleDisplacement(patrol, *layout, 45).isApprox(Vec3(-20, 30, 0)));  // 90 m: back
  EXPECT_TRUE(ObstacleDisplacement(patrol, *layout, 70).norm() < 1e-9);

  ObstacleSpec drift = o;
  drift.motion = ObstacleMotion{};
  drift.motion.kind = ObstacleMotion::Kind::kDrift;
  // The water's own displacement: the current's velocity integrated step by step.
  double y = 0;
  const double h = 1e-3;
  for (double t = 0; t < 30 - 1e-9; t += h) y += h * 0.5 * std::sin(2 * kPi * (t + 0.5 * h) / 100);
  EXPECT_NEAR(ObstacleDisplacement(drift, *layout, 30).y(), y, 1e-6);
  EXPECT_EQ(ObstacleDisplacement(drift, *layout, 30).x(), 0.0);
}

// A box coming at 2 m/s towards a capsule that stands at x = 80 (heading +x,
// tip at 82): its face, at 100 at t = 0, touches the tip at t = 9 s.
TEST(ObstacleMotionTest, QueriesSeeTheBoxWhereItIsAtTheirTime) {
  for (SonarBackend backend : {SonarBackend::kExact, SonarBackend::kBullet}) {
    auto layout = ParseLayout(LayoutWith(R"({"velocity": [-2, 0, 0]})"));
    ASSERT_TRUE(layout.ok()) << layout.status();
    WorldOptions options;
    options.sonar_backend = backend;
    auto world = World::Build(*layout, options);
    ASSERT_TRUE(world.ok()) << world.status();
    const World& w = **world;
    EXPECT_TRUE(w.has_moving_obstacles());
    EXPECT_DOUBLE_EQ(w.max_obstacle_speed(), 2.0);
    const Pose pose{{80, 50, 25}, 0.0};
    EXPECT_FALSE(w.CapsuleCollides(pose, 8.9));
    EXPECT_TRUE(w.CapsuleCollides(pose, 9.1));
    EXPECT_NEAR(w.Clearance(pose, 1000, 4.0), 10.0, 1e-9);
    EXPECT_FALSE(w.PointInObstacle({95, 50, 25}, 0.0, 2.0));
    EXPECT_TRUE(w.PointInObstacle({95, 50, 25}, 0.0, 3.0));
    EXPECT_NEAR(w.CastRay({80, 50, 25}, {1, 0, 0}, 100, backend, 5.0), 10.0, 1e-9);
    EXPECT_NEAR(w.CastSonar(pose, backend, 0.0).nearest, 20.0, 0.1);
    EXPECT_NEAR(w.CastSonar(pose, backend, 5.0).nearest, 10.0, 0.1);
    EXPECT_EQ(w.BoxesAt(5.0)[0].min, Vec3(90, 40, 0));
    EXPECT_EQ(w.BoxesAt(5.0)[1].min, w.boxes()[1].min);  // the static one stays
    // A motion check over the interval in which the box arrives sees it.
    const MotionCheck check = w.CheckMotion(pose, pose, 8.0, 10.0);
    EXPECT_TRUE(check.collides);
    // Samples 0.25 s apart (half the capsule radius at 2 m/s): the first one
    // past the contact at 9 s (s = 0.5) is at s = 0.625.
    EXPECT_GE(check.first_contact, 0.5);
    EXPECT_LE(check.first_contact, 0.625);
    EXPECT_FALSE(w.CheckMotion(pose, pose, 0.0, 8.5).collides);
  }
}

// The octree holds the static boxes only; a moving one is ray-cast where it
// is at the query's time, never where it started.
TEST(ObstacleMotionTest, OctreeSonarSeesAMovingBoxOnlyWhereItIs) {
  auto layout = ParseLayout(LayoutWith(R"({"velocity": [2, 0, 0]})"));
  ASSERT_TRUE(layout.ok()) << layout.status();
  WorldOptions options;
  options.sonar_backend = SonarBackend::kOctree;
  auto world = World::Build(*layout, options);
  ASSERT_TRUE(world.ok()) << world.status();
  const Pose pose{{80, 50, 25}, 0.0};
  EXPECT_NEAR((*world)->CastSonar(pose, SonarBackend::kOctree, 0.0).nearest, 20.0, 0.1);
  EXPECT_NEAR((*world)->CastSonar(pose, SonarBackend::kOctree, 5.0).nearest, 30.0, 0.1);
  EXPECT_NEAR((*world)->CastRay({80, 50, 25}, {1, 0, 0}, 100, SonarBackend::kOctree, 5.0), 30.0,
              1e-9);
}

// The exact and bullet back-ends agree bit for bit with obstacles moving
// among static ones (the bullet tree holds the static ones only).
TEST(ObstacleMotionTest, ExactAndBulletAgreeWithMovingObstacles) {
  auto layout =
      ParseLayout(LayoutWith(R"({"path": [[105, 50], [105, 80], [60, 80]], "speed": 3})"));
  ASSERT_TRUE(layout.ok()) << layout.status();
  // Also among enough static boxes that bullet's sonar walks its grid.
  ObstacleFieldConfig field;
  field.count = kGridFromObstacles;
  auto dense = AddObstacleField(*layout, field, 5);
  ASSERT_TRUE(dense.ok()) << dense.status();
  for (const Layout* l : {&*layout, &*dense}) {
    WorldOptions exact_options, bullet_options;
    exact_options.sonar_backend = SonarBackend::kExact;
    bullet_options.sonar_backend = SonarBackend::kBullet;
    auto exact = *World::Build(*l, exact_options);
    auto bullet = *World::Build(*l, bullet_options);
    int moving_seen = 0;
    for (int k = 0; k < 200; ++k) {
      const double t = 0.37 * k;
      const Pose pose{{40.0 + k % 17 * 9.0, 20.0 + k % 7 * 10.0, 25}, DegToRad(k * 37 % 360)};
      const SonarReading a = exact->CastSonar(pose, SonarBackend::kAuto, t);
      const SonarReading b = bullet->CastSonar(pose, SonarBackend::kAuto, t);
      for (int z = 0; z < kSonarZones; ++z) {
        EXPECT_EQ(a.zones[z].distance, b.zones[z].distance) << l->obstacles.size();
        EXPECT_EQ(a.zones[z].bearing, b.zones[z].bearing) << l->obstacles.size();
      }
      // The moving box changes what the sonar reads here.
      moving_seen += a.nearest != exact->CastSonar(pose, SonarBackend::kAuto, 0.0).nearest;
      EXPECT_EQ(exact->CapsuleCollides(pose, t), bullet->CapsuleCollides(pose, t));
    }
    EXPECT_GT(moving_seen, 5) << l->obstacles.size();
  }
}

}  // namespace
}  // namespace auvhunt::geometry

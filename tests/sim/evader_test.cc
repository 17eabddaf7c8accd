// The scripted evader (docs/model.md#the-evader) and the water current
// (docs/model.md#currents).
#include <gtest/gtest.h>

#include <cmath>

#include "common/angles.h"
#include "geometry/scenarios.h"
#include "sim/episode.h"

namespace auvhunt::sim {
namespace {

std::shared_ptr<const geometry::World> Scenario(const std::string& name) {
  auto layout = geometry::LoadScenario(name);
  EXPECT_TRUE(layout.ok()) << layout.status();
  return *geometry::World::Build(*layout);
}

// Runs an episode in which the hunters hold still (zero actions from rest).
Episode RunIdle(std::shared_ptr<const geometry::World> world, int max_steps = 0) {
  EpisodeConfig config;
  config.max_steps = max_steps;
  Episode e(world, config);
  e.set_record(true);
  e.Reset(1);
  std::vector<float> zero(e.num_hunters() * 3, 0.0f);
  EpisodeStep step;
  while (!e.done()) e.Step(zero.data(), &step);
  return e;
}

TEST(EvaderTest, EscapesWhenNobodyChases) {
  auto world = Scenario("training");
  Episode e = RunIdle(world);
  EXPECT_EQ(e.outcome(), Outcome::kEvaderEscape);
  // 4 kn over ground, ≈ 512 m to the north face: about 250 steps.
  EXPECT_GT(e.t(), 200);
  EXPECT_LT(e.t(), 320);
  const Vec3 last = e.trajectory().back().evader;
  EXPECT_GT(last.y(), 499.0);
}

TEST(EvaderTest, PassesTestAsW6WithoutEnteringIt) {
  auto world = Scenario("test-a");
  const geometry::Box w6 = world->boxes()[5];
  // W6 lies on the straight course: a straight line from start to goal crosses it.
  const Vec3 start = world->layout().evader.start, goal = world->layout().evader.goal;
  bool crosses = false;
  for (double s = 0; s <= 1; s += 0.001) crosses |= w6.Contains(start + s * (goal - start));
  ASSERT_TRUE(crosses);
  Episode e = RunIdle(world);
  EXPECT_EQ(e.outcome(), Outcome::kEvaderEscape);
  double closest = 1e9;
  for (const auto& f : e.trajectory()) {
    EXPECT_FALSE(w6.Contains(f.evader)) << "t=" << f.t;
    closest = std::min(closest, w6.Distance(f.evader));
  }
  EXPECT_LT(closest, 30.0) << "it should have come near W6 on its way";
}

TEST(EvaderTest, SpeedAndTurnLimits) {
  auto world = Scenario("test-a");
  Episode e = RunIdle(world);
  const auto& frames = e.trajectory();
  Vec3 previous = Vec3::Zero();
  for (size_t i = 1; i + 1 < frames.size(); ++i) {
    const Vec3 v = frames[i].evader - frames[i - 1].evader;  // m per 1 s step
    EXPECT_LE(v.norm(), 4 * kKnot + 1e-6);
    EXPECT_LE(std::abs(v.z()), 2 * kKnot + 1e-6);
    if (i > 1 && v.norm() > 1.9 && previous.norm() > 1.9) {
      const double angle =
          std::acos(std::clamp(v.normalized().dot(previous.normalized()), -1.0, 1.0));
      EXPECT_LE(RadToDeg(angle), 15.0 + 1e-6) << "step " << i;
    }
    previous = v;
  }
}

TEST(EvaderTest, FleesFromAHunterInRange) {
  auto world = Scenario("test-b");  // hunter F starts 41.2 m from the evader
  EpisodeConfig config;
  Episode e(world, config);
  e.set_record(true);
  e.Reset(1);
  std::vector<float> zero(e.num_hunters() * 3, 0.0f);
  EpisodeStep step;
  EXPECT_EQ(e.first_detection_step(), 0);
  const Vec3 f = e.hunters()[5].position;
  const double d0 = (e.evader().position - f).norm();
  for (int t = 0; t < 10; ++t) e.Step(zero.data(), &step);
  EXPECT_GT((e.evader().position - f).norm(), d0 + 10.0) << "moved away from F";
}

TEST(CurrentTest, MovesHuntersRelativeToTheEvader) {
  auto still = Scenario("test-a");
  auto current = Scenario("test-a-current");
  Episode a = RunIdle(still, 60);
  Episode b = RunIdle(current, 60);
  ASSERT_EQ(a.trajectory().size(), b.trajectory().size());
  const auto& fa = a.trajectory().back();
  const auto& fb = b.trajectory().back();
  // The paper current acts on the hunters only: the evader's course is the same.
  EXPECT_LT((fa.evader - fb.evader).norm(), 1e-9);
  // Hunters at rest drift with ∫ 0.5·sin(2πt/300) dt along (1, 1, 0)/√2.
  double drift = 0;
  for (int k = 0; k < 60 * 20; ++k) drift += 0.5 * std::sin(2 * kPi * (k * 0.05) / 300) * 0.05;
  const Vec3 d = fb.hunters[0].position - fa.hunters[0].position;
  EXPECT_NEAR(d.norm(), drift, 0.05 * drift);
  EXPECT_NEAR(d.x(), d.y(), 1e-6);
  EXPECT_GT(drift, 5.0);
}

TEST(CurrentTest, UniformAllMovesTheEvaderToo) {
  auto layout = *geometry::LoadScenario("test-a-current");
  layout.current->preset = "uniform_all";
  auto uniform = *geometry::World::Build(layout);
  Episode a = RunIdle(Scenario("test-a"), 30);
  Episode b = RunIdle(uniform, 30);
  EXPECT_GT((a.trajectory().back().evader - b.trajectory().back().evader).norm(), 1.0);
}

}  // namespace
}  // namespace auvhunt::sim

// Episodes: starts, jitter, termination and outcome precedence
// (docs/model.md#vehicles-and-control, #capture-rule-and-termination,
// #evaluation-protocols).
#include "sim/episode.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "common/angles.h"
#include "geometry/scenarios.h"

namespace auvhunt::sim {
namespace {

std::shared_ptr<const geometry::World> Build(const geometry::Layout& layout) {
  auto world = geometry::World::Build(layout);
  EXPECT_TRUE(world.ok()) << world.status();
  return *world;
}

geometry::Layout Open(std::vector<Vec3> hunters, Vec3 evader) {
  geometry::Layout layout;
  layout.volume = geometry::Box{{0, 0, 0}, {200, 200, 100}};
  for (const auto& h : hunters) layout.hunters.push_back({h, std::nullopt});
  layout.evader.start = evader;
  layout.evader.goal = {evader.x(), 500, evader.z()};
  return layout;
}

TEST(EpisodeTest, StartsFaceTheEvaderAtRest) {
  auto world = Build(*geometry::LoadScenario("training"));
  Episode e(world, EpisodeConfig{});
  e.Reset(0);
  for (const auto& h : e.hunters()) {
    const Vec3 d = e.evader().position - h.position;
    EXPECT_NEAR(h.heading, std::atan2(d.y(), d.x()), 1e-12);
    EXPECT_EQ(h.u, 0.0);
    EXPECT_EQ(h.w, 0.0);
  }
  EXPECT_EQ(e.spec().observation_size(), 40);
  EXPECT_EQ(e.spec().global_state_size(), 6 * 7 + 6 + 1);
}

// A recorded frame holds what the viewer shows of its step: each hunter's
// sonar reading there, its information ages (as WriteInformationAges gives
// them) and the reward terms of the step that led to it.
TEST(EpisodeTest, RecordedFramesCarrySonarAgesAndRewardTerms) {
  auto world = Build(*geometry::LoadScenario("training"));
  Episode e(world, EpisodeConfig{});
  e.set_record(true);
  e.Reset(3);
  const int n = e.num_hunters();
  std::vector<float> actions(3 * n, 0.5f);
  std::vector<float> ages(n * (n - 1));
  EpisodeStep step;
  for (int k = 0; k < 12 && !e.done(); ++k) {
    e.Step(actions.data(), &step);
    const TrajectoryFrame& f = e.trajectory().back();
    EXPECT_EQ(f.t, e.t());
    e.WriteInformationAges(ages.data());
    EXPECT_EQ(f.information_ages, ages);
    EXPECT_EQ(f.reward_terms, step.reward_terms);
    ASSERT_EQ(f.sonar.size(), static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) {
      const geometry::SonarReading direct =
          world->CastSonar(geometry::Pose{e.hunters()[i].position, e.hunters()[i].heading});
      EXPECT_EQ(f.sonar[i].nearest, direct.nearest);
      for (int z = 0; z < geometry::kSonarZones; ++z) {
        EXPECT_EQ(f.sonar[i].zones[z].distance, direct.zones[z].distance);
        EXPECT_EQ(f.sonar[i].zones[z].hit, direct.zones[z].hit);
      }
    }
  }
  const TrajectoryFrame& first = e.trajectory().front();
  EXPECT_EQ(first.t, 0);
  EXPECT_TRUE(first.reward_terms.empty());
  EXPECT_EQ(first.information_ages.size(), static_cast<size_t>(n * (n - 1)));
  EXPECT_EQ(first.sonar.size(), static_cast<size_t>(n));
}

TEST(EpisodeTest, JitterStaysWithinBoundsAndValid) {
  auto world = Build(*geometry::LoadScenario("training"));
  EpisodeConfig config;
  config.jitter = true;
  Episode e(world, config);
  const auto& layout = world->layout();
  bool moved = false;
  for (uint64_t seed = 0; seed < 50; ++seed) {
    e.Reset(1000000 + seed);
    for (int i = 0; i < 6; ++i) {
      const Vec3 d = e.hunters()[i].position - layout.hunters[i].pos;
      EXPECT_LE(std::abs(d.x()), 10.0);
      EXPECT_LE(std::abs(d.y()), 10.0);
      EXPECT_LE(std::abs(d.z()), 5.0);
      EXPECT_FALSE(world->CapsuleCollides({e.hunters()[i].position, e.hunters()[i].heading}));
      moved |= d.norm() > 1.0;
    }
    EXPECT_LE((e.evader().position - layout.evader.start).norm(), std::sqrt(10 * 10 * 2 + 25.0));
  }
  EXPECT_TRUE(moved);
}

TEST(EpisodeTest, DrivingIntoAWallIsAnObstacleCollision) {
  geometry::Layout layout = Open({{50, 100, 50}}, {150, 20, 50});
  geometry::ObstacleSpec wall;
  wall.box = geometry::Box{{80, 0, 0}, {81, 200, 100}};
  layout.obstacles = {wall};
  layout.hunters[0].heading_deg = 0;  // east, at the wall
  auto world = Build(layout);
  Episode e(world, EpisodeConfig{});
  e.Reset(0);
  const float full[3] = {1, 0, 0};
  EpisodeStep step;
  while (!e.done()) e.Step(full, &step);
  EXPECT_EQ(e.outcome(), Outcome::kObstacleCollision);
  EXPECT_TRUE(step.terminated);
  EXPECT_FALSE(step.truncated);
  EXPECT_FLOAT_EQ(step.reward_terms[4], -100.0f);
  EXPECT_LT(e.hunters()[0].position.x(), 81.0) << "no tunnelling";
}

// One hunter standing still at (50, 100, 50), heading east, and `box`
// moving west at `speed` m/s; the episode run to its end.
std::unique_ptr<Episode> StandStill(const geometry::Box& box, double speed,
                                    const geometry::WorldOptions& options = {}) {
  geometry::Layout layout = Open({{50, 100, 50}}, {150, 20, 50});
  geometry::ObstacleSpec moving;
  moving.box = box;
  moving.motion.kind = geometry::ObstacleMotion::Kind::kVelocity;
  moving.motion.velocity = Vec3(-speed, 0, 0);
  layout.obstacles = {moving};
  layout.hunters[0].heading_deg = 0;
  auto world = geometry::World::Build(layout, options);
  EXPECT_TRUE(world.ok()) << world.status();
  auto e = std::make_unique<Episode>(*world, EpisodeConfig{});
  e->Reset(0);
  const float stay[3] = {0, 0, 0};
  EpisodeStep step;
  while (!e->done()) e->Step(stay, &step);
  return e;
}

// A box moving at 2 m/s towards a hunter that stands still (its capsule's
// tip at x = 52): its face, at x = 131 at t = 0, reaches the tip at
// t = 39.5 s, in the episode's 40th step.
TEST(EpisodeTest, AMovingBoxReachesAHunterThatStandsStill) {
  auto e = StandStill(geometry::Box{{131, 80, 0}, {141, 120, 100}}, 2.0);
  EXPECT_EQ(e->outcome(), Outcome::kObstacleCollision);
  EXPECT_EQ(e->t(), 40);
  EXPECT_NEAR(e->hunters()[0].position.x(), 50.0, 1e-9) << "the hunter did not move";
}

// The thinnest wall at the fastest obstacle speed: a 1 mm wall at 10 m/s
// passes 0.5 m per sub-step, more than a 0.2 m vehicle's whole capsule, so
// a check at each sub-step's end alone would miss it (it is at 50.23 after
// 8 s and at 49.73 one sub-step later, the capsule spanning 49.9–50.1); the
// swept check sees it reach the standing capsule's tip at t = 8.013 s.
TEST(EpisodeTest, AFastThinWallDoesNotTunnelThroughASmallVehicle) {
  geometry::WorldOptions small;
  small.capsule = geometry::CapsuleShape{0.05, 0.1};
  auto e = StandStill(geometry::Box{{130.23, 0, 0}, {130.231, 200, 100}},
                      geometry::kMaxObstacleSpeedMps, small);
  EXPECT_EQ(e->outcome(), Outcome::kObstacleCollision);
  EXPECT_EQ(e->t(), 9);
}

TEST(EpisodeTest, LeavingTheVolumeIsOutOfBounds) {
  geometry::Layout layout = Open({{190, 100, 50}}, {20, 20, 50});
  layout.hunters[0].heading_deg = 0;
  auto world = Build(layout);
  Episode e(world, EpisodeConfig{});
  e.Reset(0);
  const float full[3] = {1, 0, 0};
  EpisodeStep step;
  while (!e.done()) e.Step(full, &step);
  EXPECT_EQ(e.outcome(), Outcome::kOutOfBounds);
}

TEST(EpisodeTest, TwoHuntersMeetingIsAHunterCollision) {
  geometry::Layout layout = Open({{90, 100, 50}, {110, 100, 50}}, {20, 20, 50});
  layout.hunters[0].heading_deg = 0;
  layout.hunters[1].heading_deg = 180;
  auto world = Build(layout);
  Episode e(world, EpisodeConfig{});
  e.Reset(0);
  const float full[6] = {1, 0, 0, 1, 0, 0};
  EpisodeStep step;
  while (!e.done()) e.Step(full, &step);
  EXPECT_EQ(e.outcome(), Outcome::kHunterCollision);
  EXPECT_LT(e.t(), 20);
}

TEST(EpisodeTest, CaptureAtTheStartOfARing) {
  // Six hunters already on a 30 m ring: captured at the end of step 1.
  const Vec3 c(100, 100, 50);
  std::vector<Vec3> ring;
  for (int i = 0; i < 6; ++i) {
    ring.push_back(c + 30.0 * Vec3(std::cos(i * kPi / 3), std::sin(i * kPi / 3), 0));
  }
  auto world = Build(Open(ring, c));
  Episode e(world, EpisodeConfig{});
  e.Reset(0);
  std::vector<float> zero(18, 0.0f);
  EpisodeStep step;
  e.Step(zero.data(), &step);
  EXPECT_EQ(e.outcome(), Outcome::kCapture);
  EXPECT_EQ(e.t(), 1);
  for (int i = 0; i < 6; ++i) EXPECT_FLOAT_EQ(step.reward_terms[i * kNumRewardTerms + 4], 100.0f);
}

TEST(EpisodeTest, TimeoutIsTruncationNotTermination) {
  auto world = Build(*geometry::LoadScenario("training"));
  EpisodeConfig config;
  config.max_steps = 5;
  Episode e(world, config);
  e.Reset(0);
  std::vector<float> zero(18, 0.0f);
  EpisodeStep step;
  for (int t = 0; t < 5; ++t) e.Step(zero.data(), &step);
  EXPECT_EQ(e.outcome(), Outcome::kTimeout);
  EXPECT_TRUE(step.truncated);
  EXPECT_FALSE(step.terminated);
}

TEST(EpisodeTest, CollisionBeatsCaptureInTheSameStep) {
  // A capturing ring in which two hunters collide during the first step.
  const Vec3 c(100, 100, 50);
  std::vector<Vec3> ring;
  for (int i = 0; i < 6; ++i) {
    ring.push_back(c + 30.0 * Vec3(std::cos(i * kPi / 3), std::sin(i * kPi / 3), 0));
  }
  ring[1] = ring[0] + Vec3(0, 3.05, 0);  // capsules 5 cm apart, T-shaped
  geometry::Layout layout = Open(ring, c);
  layout.hunters[0].heading_deg = 0;
  layout.hunters[1].heading_deg = -90;  // pointing at hunter 0
  auto world = Build(layout);
  Episode e(world, EpisodeConfig{});
  e.Reset(0);
  std::vector<float> actions(18, 0.0f);
  actions[3] = 1.0f;  // hunter 1 speeds up towards hunter 0
  EpisodeStep step;
  e.Step(actions.data(), &step);
  EXPECT_EQ(e.outcome(), Outcome::kHunterCollision);
}

TEST(EpisodeTest, OutcomeNamesRoundTrip) {
  for (int i = 0; i < kNumOutcomes; ++i) {
    const auto o = static_cast<Outcome>(i);
    EXPECT_EQ(OutcomeFromName(OutcomeName(o)), o);
  }
  EXPECT_FALSE(OutcomeFromName("victory").has_value());
  EXPECT_LT(OutcomePriority(Outcome::kObstacleCollision),
            OutcomePriority(Outcome::kHunterCollision));
  EXPECT_LT(OutcomePriority(Outcome::kHunterCollision), OutcomePriority(Outcome::kOutOfBounds));
  EXPECT_LT(OutcomePriority(Outcome::kOutOfBounds), OutcomePriority(Outcome::kCapture));
  EXPECT_LT(OutcomePriority(Outcome::kCapture), OutcomePriority(Outcome::kEvaderEscape));
  EXPECT_LT(OutcomePriority(Outcome::kEvaderEscape), OutcomePriority(Outcome::kTimeout));
}

}  // namespace
}  // namespace auvhunt::sim

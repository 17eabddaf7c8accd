// The capture curriculum's episode changes (sim/difficulty.h): the k-nearest
// capture rule, scaled starts kept clear, the evader's speed, and the chooser
// hook of the batched env through the same-step auto-reset.
#include "sim/difficulty.h"

#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "geometry/scenarios.h"
#include "sim/episode.h"
#include "sim/local_batched_env.h"
#include "sim/rules.h"

namespace auvhunt::sim {
namespace {

TEST(DifficultyTest, TheNearestHuntersMeetTheRule) {
  geometry::CaptureSpec rule;  // 40 m, gap 120°
  const Vec3 evader(0, 0, 0);
  // One hunter 10 m east, the others far away.
  std::vector<Vec3> hunters = {{10, 0, 0}, {300, 0, 0}, {0, 300, 0}};
  EXPECT_FALSE(IsCaptured(rule, hunters, evader));
  Difficulty one_hunter;
  one_hunter.hunters_required = 1;
  const geometry::CaptureSpec one = ApplyDifficulty(rule, one_hunter);
  EXPECT_FALSE(one.gap_rule);  // below three hunters there is no gap
  EXPECT_TRUE(IsCaptured(one, hunters, evader, 1));
  EXPECT_FALSE(IsCaptured(one, hunters, evader, 2));  // the second nearest is 300 m away
  EXPECT_EQ(NearestHunters(hunters, evader, 2).size(), 2u);
  EXPECT_EQ(NearestHunters(hunters, evader, 1)[0].x(), 10);
  // The team potential is taken over the same k.
  EXPECT_DOUBLE_EQ(TeamPotential(one, hunters, evader, 1), 0.0);
  EXPECT_LT(TeamPotential(one, hunters, evader, 0), 0.0);
}

TEST(DifficultyTest, ValidateNamesTheField) {
  Difficulty d;
  d.start_scale = 0;
  EXPECT_NE(d.Validate().message().find("start_scale"), std::string::npos);
  d = Difficulty{};
  d.max_gap_deg = 400;
  EXPECT_NE(d.Validate().message().find("max_gap_deg"), std::string::npos);
  d = Difficulty{};
  d.evader_speed_scale = 1.5;
  EXPECT_NE(d.Validate().message().find("evader_speed_scale"), std::string::npos);
  EXPECT_TRUE(Difficulty{}.IsDefault());
}

TEST(DifficultyTest, ScaledStartsStayClearAndKeepTheirDepth) {
  auto world = *geometry::World::Build(*geometry::LoadScenario("training"));
  EpisodeConfig config;
  config.jitter = true;
  Episode full(world, config), near(world, config);
  Difficulty d;
  d.start_scale = 0.05;  // crowds every hunter onto the evader: pushed back out
  near.set_difficulty(d);
  for (uint64_t seed = 0; seed < 20; ++seed) {
    full.Reset(seed);
    near.Reset(seed);
    const Vec3 e = near.evader().position;
    for (int i = 0; i < near.num_hunters(); ++i) {
      const Vec3 p = near.hunters()[i].position, q = full.hunters()[i].position;
      EXPECT_DOUBLE_EQ(p.z(), q.z());
      EXPECT_LE((p - e).head<2>().norm(), (q - e).head<2>().norm() + 1e-9);
      EXPECT_TRUE(world->volume().Contains(p));
      EXPECT_FALSE(world->PointInObstacle(p, 2.0));
      for (int j = 0; j < i; ++j) EXPECT_GE((near.hunters()[j].position - p).norm(), 4.0);
    }
  }
}

TEST(DifficultyTest, TheEvaderMovesAtTheScaledSpeed) {
  auto world = *geometry::World::Build(*geometry::LoadScenario("training"));
  Episode full(world, EpisodeConfig{}), slow(world, EpisodeConfig{});
  Difficulty d;
  d.evader_speed_scale = 0.5;
  slow.set_difficulty(d);
  full.Reset(1);
  slow.Reset(1);
  std::vector<float> zero(3 * full.num_hunters(), 0.0f);
  EpisodeStep out;
  full.Step(zero.data(), &out);
  slow.Step(zero.data(), &out);
  EXPECT_NEAR(slow.evader().velocity.norm(), 0.5 * full.evader().velocity.norm(), 1e-9);
}

TEST(DifficultyTest, TheChooserSetsEveryEpisodeIncludingAutoResets) {
  auto world = *geometry::World::Build(*geometry::LoadScenario("training"));
  BatchConfig c;
  c.num_envs = 2;
  c.episode.max_steps = 3;
  auto env = *LocalBatchedEnv::Create(world, c);
  std::vector<int64_t> asked;
  ASSERT_TRUE(env->SetDifficultyChooser([&](int64_t e) {
                   asked.push_back(e);
                   Difficulty d;
                   d.hunters_required = static_cast<int>(e % 3) + 1;
                   return d;
                 })
                  .ok());
  BatchStep step;
  ASSERT_TRUE(env->Reset(&step).ok());
  std::vector<float> zero(2 * 6 * 3, 0.0f);
  for (int t = 0; t < 3; ++t) ASSERT_TRUE(env->Step(zero, &step).ok());
  EXPECT_EQ(asked, (std::vector<int64_t>{0, 1, 2, 3}));
  EXPECT_EQ(env->episode(0).difficulty().hunters_required, 3);  // episode 2
  EXPECT_EQ(env->episode(1).difficulty().hunters_required, 1);  // episode 3
}

}  // namespace
}  // namespace auvhunt::sim

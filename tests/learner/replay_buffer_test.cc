// Replay buffer: transitions across auto-reset, sampling, save/load.
#include "learner/replay_buffer.h"

#include <gtest/gtest.h>

#include "geometry/scenarios.h"
#include "sim/local_batched_env.h"
#include "sim/policy.h"

namespace auvhunt::learner {
namespace {

TEST(ReplayBufferTest, StoresFinalObservationsAndRoundTrips) {
  auto world = *geometry::World::Build(*geometry::LoadScenario("training"));
  sim::BatchConfig config;
  config.num_envs = 3;
  config.episode.max_steps = 4;
  auto env = *sim::LocalBatchedEnv::Create(world, config);
  const auto& spec = env->spec();
  ReplayBuffer buffer(1000, spec.num_hunters, spec.observation_size(), spec.global_state_size());
  sim::RandomPolicy policy(spec, 3);
  sim::BatchStep step, next;
  ASSERT_TRUE(env->Reset(&step).ok());
  std::vector<float> actions;
  for (int t = 0; t < 4; ++t) {
    policy.Act(step, &actions);
    ASSERT_TRUE(env->Step(actions, &next).ok());
    buffer.Add(step, actions, next);
    if (t == 3) {
      // The episodes timed out: next_obs is the final observation, done = 0.
      ASSERT_EQ(next.ended.size(), 3u);
    }
    std::swap(step, next);
  }
  EXPECT_EQ(buffer.size(), 12);
  std::mt19937_64 rng(1), rng2(1);
  TransitionBatch a, b;
  buffer.Sample(64, &rng, &a);
  for (float v : a.done) EXPECT_EQ(v, 0.0f) << "timeouts are truncations";

  const std::string path = ::testing::TempDir() + "/replay.bin";
  ASSERT_TRUE(buffer.Save(path).ok());
  ReplayBuffer loaded(1000, spec.num_hunters, spec.observation_size(), spec.global_state_size());
  ASSERT_TRUE(loaded.Load(path).ok());
  EXPECT_EQ(loaded.size(), 12);
  buffer.Sample(64, &rng2, &a);
  std::mt19937_64 rng3(1);
  loaded.Sample(64, &rng3, &b);
  EXPECT_EQ(a.obs, b.obs);
  EXPECT_EQ(a.next_obs, b.next_obs);
  EXPECT_EQ(a.reward, b.reward);
  EXPECT_EQ(a.global, b.global);

  ReplayBuffer other(1000, 2, spec.observation_size(), spec.global_state_size());
  EXPECT_NE(other.Load(path).message().find("shapes differ"), std::string::npos);
}

}  // namespace
}  // namespace auvhunt::learner

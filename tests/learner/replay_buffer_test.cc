// Replay buffer: transitions across auto-reset, sampling, save/load.
#include "learner/replay_buffer.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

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

  // A header that declares more rows than the buffer holds, or than the file
  // holds, is refused before anything is read or changed.
  // The header's fields: capacity, hunters, obs, global, size, next, added, labelled.
  auto patched = [&](int64_t size, int64_t next, int64_t added) {
    const std::string copy = ::testing::TempDir() + "/replay-patched.bin";
    std::filesystem::copy_file(path, copy, std::filesystem::copy_options::overwrite_existing);
    std::fstream f(copy, std::ios::in | std::ios::out | std::ios::binary);
    const int64_t fields[3] = {size, next, added};
    f.seekp(8 + 8 * 4);
    f.write(reinterpret_cast<const char*>(fields), sizeof fields);
    return copy;
  };
  ReplayBuffer target(1000, spec.num_hunters, spec.observation_size(), spec.global_state_size());
  const absl::Status over = target.Load(patched(int64_t{1} << 30, 12, int64_t{1} << 30));
  EXPECT_NE(over.message().find("corrupt header"), std::string::npos) << over;
  const absl::Status more = target.Load(patched(13, 13, 13));
  EXPECT_NE(more.message().find("its header declares"), std::string::npos) << more;
  EXPECT_EQ(target.size(), 0);
  const std::string cut = patched(12, 12, 12);
  std::filesystem::resize_file(cut, std::filesystem::file_size(cut) - 4);
  EXPECT_NE(target.Load(cut).message().find("truncated or corrupt"), std::string::npos);
  EXPECT_EQ(target.size(), 0);
}

}  // namespace
}  // namespace auvhunt::learner

// SAC on problems whose answer is known, checkpoints, and exported actors.
#include "learner/sac_agent.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <random>

#include "learner/exported_actor.h"

namespace auvhunt::learner {
namespace {

// One-step problems: reward = f(action), done = 1. SAC must find the argmax.
TransitionBatch BanditBatch(int b, int h, int d, std::mt19937* rng, float target) {
  std::uniform_real_distribution<float> u(-1, 1);
  TransitionBatch t;
  t.size = b;
  t.obs.resize(b * h * d);
  for (auto& x : t.obs) x = u(*rng);
  t.next_obs = t.obs;
  t.action.resize(b * h * 3);
  for (auto& x : t.action) x = u(*rng);
  t.reward.resize(b * h);
  for (int i = 0; i < b * h; ++i) {
    // Best action: a0 = target, others irrelevant.
    const float a0 = t.action[i * 3];
    t.reward[i] = -(a0 - target) * (a0 - target);
  }
  t.done.assign(b, 1.0f);
  return t;
}

class SacAgentTest : public ::testing::TestWithParam<std::tuple<NetworkLayout, CriticInput>> {};

TEST_P(SacAgentTest, FindsTheBestActionOfABandit) {
  SacConfig config;
  config.hidden = 32;
  config.batch_size = 128;
  config.layout = std::get<0>(GetParam());
  config.critic = std::get<1>(GetParam());
  config.actor_lr = config.critic_lr = 1e-3;
  const int h = 2, d = 4;
  SacAgent agent(h, d, config, 3);
  std::mt19937 rng(5);
  for (int i = 0; i < 1500; ++i) agent.Update(BanditBatch(128, h, d, &rng, 0.6f));
  std::vector<float> obs(10 * h * d, 0.2f), actions;
  agent.Act(obs, 10, true, &actions);
  for (int k = 0; k < 10 * h; ++k) EXPECT_NEAR(actions[k * 3], 0.6f, 0.15f) << k;
}

INSTANTIATE_TEST_SUITE_P(
    Layouts, SacAgentTest,
    ::testing::Combine(::testing::Values(NetworkLayout::kLoop, NetworkLayout::kEnsemble,
                                         NetworkLayout::kShared),
                       ::testing::Values(CriticInput::kPaper, CriticInput::kIndependent)));

}  // namespace
}  // namespace auvhunt::learner

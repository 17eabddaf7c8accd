// MADDPG on problems whose answer is known, its exploration noise,
// checkpoints, cloning and exported actors.
#include "learner/maddpg_agent.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>
#include <vector>

#include "learner/exported_actor.h"
#include "learner/sac_agent.h"
#include "sim/env_config.h"

namespace auvhunt::learner {
namespace {

// One-step problems: reward = −(a0 − target)², done = 1; with `central_dim`
// > 0 the rows carry a global state too.
TransitionBatch BanditBatch(int b, int h, int d, std::mt19937* rng, float target,
                            int central_dim = 0) {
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
    const float a0 = t.action[i * 3];
    t.reward[i] = -(a0 - target) * (a0 - target);
  }
  t.done.assign(b, 1.0f);
  t.central.resize(static_cast<size_t>(b) * h * central_dim);
  for (auto& x : t.central) x = u(*rng);
  t.next_central = t.central;
  return t;
}

SacConfig Networks(CriticInput critic = CriticInput::kJoint) {
  SacConfig c;
  c.hidden = 32;
  c.batch_size = 128;
  c.critic = critic;
  c.actor_lr = 1e-3;
  c.critic_lr = 3e-3;
  return c;
}

std::string TempDir(const std::string& name) {
  const std::string dir = ::testing::TempDir() + "/" + name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

class MaddpgBanditTest : public ::testing::TestWithParam<std::tuple<NetworkLayout, CriticInput>> {};

TEST_P(MaddpgBanditTest, FindsTheBestActionOfABandit) {
  SacConfig networks = Networks(std::get<1>(GetParam()));
  networks.layout = std::get<0>(GetParam());
  const int h = 2, d = 4, c = 5;
  MaddpgAgent agent(h, d, networks, MaddpgConfig{}, 3, c);
  std::mt19937 rng(5);
  for (int i = 0; i < 1500; ++i) agent.Update(BanditBatch(128, h, d, &rng, 0.6f, c));
  std::vector<float> obs(10 * h * d, 0.2f), actions;
  agent.Act(obs, 10, true, &actions);
  for (int k = 0; k < 10 * h; ++k) EXPECT_NEAR(actions[k * 3], 0.6f, 0.15f) << k;
}

INSTANTIATE_TEST_SUITE_P(
    Layouts, MaddpgBanditTest,
    ::testing::Combine(::testing::Values(NetworkLayout::kLoop, NetworkLayout::kShared),
                       ::testing::Values(CriticInput::kJoint, CriticInput::kGlobal)));

TEST(MaddpgAgentTest, ExplorationNoiseFallsLinearlyAndStaysInTheUnitBox) {
  MaddpgConfig config;
  config.noise_start = 0.4;
  config.noise_end = 0.1;
  config.noise_decay_transitions = 100;
  const int h = 3, d = 4;
  MaddpgAgent agent(h, d, Networks(), config, 1);
  EXPECT_DOUBLE_EQ(agent.exploration_noise(), 0.4);
  const std::vector<float> obs(50 * h * d, 0.3f);
  std::vector<float> deterministic, noisy;
  agent.Act(obs, 50, true, &deterministic);
  EXPECT_DOUBLE_EQ(agent.exploration_noise(), 0.4) << "deterministic actions do not explore";
  agent.Act(obs, 50, false, &noisy);
  EXPECT_NEAR(agent.exploration_noise(), 0.25, 1e-12);
  double spread = 0.0;
  for (size_t i = 0; i < noisy.size(); ++i) {
    EXPECT_LE(std::abs(noisy[i]), 1.0f);
    spread += (noisy[i] - deterministic[i]) * (noisy[i] - deterministic[i]);
  }
  EXPECT_NEAR(std::sqrt(spread / noisy.size()), 0.4, 0.08) << "σ of the first 50 transitions";
  agent.Act(obs, 50, false, &noisy);
  agent.Act(obs, 50, false, &noisy);
  EXPECT_DOUBLE_EQ(agent.exploration_noise(), 0.1) << "σ ends at noise_end";
}

TEST(MaddpgAgentTest, SaveLoadRoundTripAndTheSameNextUpdate) {
  const int h = 3, d = 5;
  std::mt19937 rng(2);
  MaddpgAgent a(h, d, Networks(), MaddpgConfig{}, 11);
  a.SetActorInput({0.1f, -0.2f, 0.3f, 0.0f, 0.5f}, {2.0f, 0.5f, 1.0f, 4.0f, 1.5f});
  std::vector<float> obs(2 * h * d, 0.7f), acted;
  for (int i = 0; i < 20; ++i) {
    a.Update(BanditBatch(32, h, d, &rng, 0.3f));
    a.Act(obs, 2, false, &acted);
  }
  const std::string dir = TempDir("maddpg_ckpt");
  ASSERT_TRUE(a.Save(dir).ok());

  const TransitionBatch next = BanditBatch(32, h, d, &rng, 0.3f);
  const UpdateStats sa = a.Update(next);
  MaddpgAgent b(h, d, Networks(), MaddpgConfig{}, 999);
  ASSERT_TRUE(b.Load(dir).ok());
  EXPECT_EQ(b.num_updates(), 20);
  EXPECT_EQ(b.exploration_noise(), a.exploration_noise());
  const UpdateStats sb = b.Update(next);
  EXPECT_EQ(sa.critic_loss, sb.critic_loss);
  EXPECT_EQ(sa.actor_loss, sb.actor_loss);
  EXPECT_EQ(a.ParameterChecksum(), b.ParameterChecksum());
  std::vector<float> from_a, from_b;
  a.Act(obs, 2, false, &from_a);
  b.Act(obs, 2, false, &from_b);
  EXPECT_EQ(from_a, from_b) << "the noise generator and the standardisation are restored";

  SacConfig bigger = Networks();
  bigger.hidden = 64;
  MaddpgAgent c(h, d, bigger, MaddpgConfig{}, 1);
  const absl::Status s = c.Load(dir);
  EXPECT_NE(s.message().find("shape"), std::string::npos) << s;

  // A SAC checkpoint is not a MADDPG one, and says so.
  SacAgent sac(h, d, SacConfig{}, 1);
  const std::string sac_dir = TempDir("maddpg_sac_ckpt");
  ASSERT_TRUE(sac.Save(sac_dir).ok());
  const absl::Status not_maddpg = b.Load(sac_dir);
  EXPECT_NE(not_maddpg.message().find("not a MADDPG checkpoint"), std::string::npos) << not_maddpg;
}

TEST(MaddpgAgentTest, CloningIsFiniteOnSaturatedActionsAndImitates) {
  const int h = 2, d = 4;
  MaddpgAgent agent(h, d, Networks(), MaddpgConfig{}, 6);
  std::mt19937 rng(3);
  TransitionBatch batch = BanditBatch(64, h, d, &rng, 0.0f);
  // The demonstrator's saturated action: +1 where the first observation is
  // positive, −1 elsewhere.
  for (int r = 0; r < 64 * h; ++r) {
    for (int c = 0; c < 3; ++c) batch.action[r * 3 + c] = batch.obs[r * d] > 0 ? 1.0f : -1.0f;
  }
  double first = 0.0, last = 0.0;
  for (int k = 0; k < 400; ++k) {
    last = agent.PretrainActor(batch);
    ASSERT_TRUE(std::isfinite(last)) << k;
    if (k == 0) first = last;
  }
  EXPECT_EQ(agent.num_updates(), 0) << "pretraining is not counted";
  EXPECT_LT(last, 0.25 * first);
  EXPECT_TRUE(std::isfinite(agent.ImitationUpdate(batch)));
  EXPECT_EQ(agent.num_updates(), 1);
}

TEST(MaddpgAgentTest, ExportedActorsMatchTheAgentsDeterministicActions) {
  for (NetworkLayout layout : {NetworkLayout::kEnsemble, NetworkLayout::kShared}) {
    SacConfig networks = Networks();
    networks.layout = layout;
    const int h = 6, d = 40;
    MaddpgAgent agent(h, d, networks, MaddpgConfig{}, 4);
    std::vector<float> mean(d), scale(d);
    for (int k = 0; k < d; ++k) {
      mean[k] = 0.05f * (k % 7) - 0.1f;
      scale[k] = 0.5f + 0.25f * (k % 5);
    }
    agent.SetActorInput(mean, scale);
    std::mt19937 rng(8);
    for (int i = 0; i < 5; ++i) agent.Update(BanditBatch(16, h, d, &rng, 0.0f));
    const std::string dir = TempDir(std::string("maddpg_actors_") + NetworkLayoutName(layout));
    ASSERT_TRUE(agent.ExportActors(dir + "/actors.bin").ok());
    ActorInfo info;
    info.algorithm = "maddpg";
    info.num_hunters = h;
    info.obs_dim = d;
    info.hidden = networks.hidden;
    info.members = layout == NetworkLayout::kShared ? 1 : h;
    info.outputs = agent.actor_outputs();
    sim::EpisodeConfig episode;
    episode.max_steps = 500;
    const sim::EnvSpec spec =
        sim::MakeEnvSpec(h, episode, geometry::Box{}, geometry::SonarConfig{});
    for (const auto& f : spec.observation) info.observation_names.push_back(f.name);
    info.spec = spec;
    ASSERT_TRUE(WriteActorInfo(dir, info).ok());
    auto actor = ExportedActor::Load(dir);
    ASSERT_TRUE(actor.ok()) << actor.status();
    EXPECT_EQ(actor->info().outputs, 3);
    std::uniform_real_distribution<float> u(-1, 1);
    std::vector<float> obs(4 * h * d);
    for (auto& x : obs) x = u(rng);
    std::vector<float> expected, got;
    agent.Act(obs, 4, true, &expected);
    actor->Act(obs, 4, &got);
    ASSERT_EQ(expected.size(), got.size());
    for (size_t i = 0; i < got.size(); ++i) EXPECT_NEAR(got[i], expected[i], 1e-5) << i;
  }
}

}  // namespace
}  // namespace auvhunt::learner

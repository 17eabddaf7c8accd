// SAC on problems whose answer is known, checkpoints, and exported actors.
#include "learner/sac_agent.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <random>
#include <vector>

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
  // The entropy bonus pulls a tanh-squashed policy towards 0, so allow a margin.
  std::vector<float> obs(10 * h * d, 0.2f), actions;
  agent.Act(obs, 10, true, &actions);
  for (int k = 0; k < 10 * h; ++k) EXPECT_NEAR(actions[k * 3], 0.6f, 0.2f) << k;
}

INSTANTIATE_TEST_SUITE_P(
    Layouts, SacAgentTest,
    ::testing::Combine(::testing::Values(NetworkLayout::kLoop, NetworkLayout::kEnsemble,
                                         NetworkLayout::kShared),
                       ::testing::Values(CriticInput::kPaper, CriticInput::kIndependent)));

}  // namespace
}  // namespace auvhunt::learner

namespace auvhunt::learner {
namespace {

std::string TempDir(const std::string& name) {
  const std::string dir = ::testing::TempDir() + "/" + name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

TEST(SacCheckpointTest, SaveLoadRoundTripAndTheSameNextUpdate) {
  SacConfig config;
  config.hidden = 16;
  config.batch_size = 32;
  const int h = 3, d = 5;
  std::mt19937 rng(2);
  SacAgent a(h, d, config, 11);
  a.SetActorInput({0.1f, -0.2f, 0.3f, 0.0f, 0.5f}, {2.0f, 0.5f, 1.0f, 4.0f, 1.5f});
  for (int i = 0; i < 20; ++i) a.Update(BanditBatch(32, h, d, &rng, 0.3f));
  const std::string dir = TempDir("sac_ckpt");
  ASSERT_TRUE(a.Save(dir).ok());

  // The uninterrupted run takes its next update...
  const TransitionBatch next = BanditBatch(32, h, d, &rng, 0.3f);
  const UpdateStats sa = a.Update(next);
  const double after_a = a.ParameterChecksum();

  // ...and a resumed one (fresh agent, then Load restores weights, optimiser
  // state and the agent's generator) takes the very same update.
  SacAgent b(h, d, config, 999);
  ASSERT_TRUE(b.Load(dir).ok());
  EXPECT_EQ(b.num_updates(), 20);
  const UpdateStats sb = b.Update(next);
  EXPECT_EQ(sa.critic_loss, sb.critic_loss);
  EXPECT_EQ(sa.actor_loss, sb.actor_loss);
  EXPECT_EQ(sa.alpha, sb.alpha);
  EXPECT_EQ(after_a, b.ParameterChecksum());
  const std::vector<float> obs(2 * h * d, 0.7f);
  std::vector<float> from_a, from_b;
  a.Act(obs, 2, true, &from_a);
  b.Act(obs, 2, true, &from_b);
  EXPECT_EQ(from_a, from_b) << "the input standardisation is restored";

  // Loading networks of another size fails with a clear message.
  SacConfig bigger = config;
  bigger.hidden = 32;
  SacAgent c(h, d, bigger, 1);
  const absl::Status s = c.Load(dir);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("shape"), std::string::npos) << s;
}

// Each agent draws from a generator of its own: two agents of one seed make
// the same weights and, called in turn, the same sampled actions.
TEST(SacSeedTest, AgentsOfOneSeedAreAlikeWhateverIsDrawnBetween) {
  SacConfig config;
  config.hidden = 16;
  const int h = 2, d = 4;
  SacAgent a(h, d, config, 7);
  SacAgent b(h, d, config, 7);
  SacAgent other(h, d, config, 8);
  EXPECT_EQ(a.ParameterChecksum(), b.ParameterChecksum());
  EXPECT_NE(a.ParameterChecksum(), other.ParameterChecksum());
  const std::vector<float> obs(3 * h * d, 0.1f);
  for (int i = 0; i < 3; ++i) {
    std::vector<float> from_a, from_other, from_b;
    a.Act(obs, 3, false, &from_a);
    other.Act(obs, 3, false, &from_other);
    b.Act(obs, 3, false, &from_b);
    EXPECT_EQ(from_a, from_b) << i;
  }
  std::mt19937 rng(4);
  const TransitionBatch batch = BanditBatch(32, h, d, &rng, 0.3f);
  EXPECT_EQ(a.Update(batch).actor_loss, b.Update(batch).actor_loss);
  EXPECT_EQ(a.ParameterChecksum(), b.ParameterChecksum());
}

TEST(ExportedActorTest, MatchesTheAgentsDeterministicActions) {
  for (NetworkLayout layout :
       {NetworkLayout::kLoop, NetworkLayout::kEnsemble, NetworkLayout::kShared}) {
    SacConfig config;
    config.hidden = 24;
    config.layout = layout;
    const int h = 6, d = 40;
    SacAgent agent(h, d, config, 4);
    std::mt19937 rng(8);
    // A standardised input, folded into the exported first layer.
    std::vector<float> mean(d), scale(d);
    for (int k = 0; k < d; ++k) {
      mean[k] = 0.05f * (k % 7) - 0.1f;
      scale[k] = 0.5f + 0.25f * (k % 5);
    }
    agent.SetActorInput(mean, scale);
    for (int i = 0; i < 5; ++i) agent.Update(BanditBatch(16, h, d, &rng, 0.0f));
    const std::string dir = TempDir(std::string("actors_") + NetworkLayoutName(layout));
    ASSERT_TRUE(agent.ExportActors(dir + "/actors.bin").ok());
    ActorInfo info;
    info.algorithm = "sac";
    info.num_hunters = h;
    info.obs_dim = d;
    info.hidden = config.hidden;
    info.members = layout == NetworkLayout::kShared ? 1 : h;
    auto make_spec = [](int hunters, bool relative_bearing) {
      sim::EpisodeConfig episode;
      episode.max_steps = 500;
      episode.relative_bearing = relative_bearing;
      return sim::MakeEnvSpec(hunters, episode, geometry::Box{}, geometry::SonarConfig{});
    };
    const sim::EnvSpec spec = make_spec(h, false);
    for (const auto& f : spec.observation) info.observation_names.push_back(f.name);
    info.spec = spec;
    ASSERT_TRUE(WriteActorInfo(dir, info).ok());
    auto actor = ExportedActor::Load(dir);
    ASSERT_TRUE(actor.ok()) << actor.status();
    std::uniform_real_distribution<float> u(-1, 1);
    std::vector<float> obs(4 * h * d);
    for (auto& x : obs) x = u(rng);
    std::vector<float> expected, got;
    agent.Act(obs, 4, true, &expected);
    actor->Act(obs, 4, &got);
    ASSERT_EQ(expected.size(), got.size());
    for (size_t i = 0; i < got.size(); ++i) EXPECT_NEAR(got[i], expected[i], 1e-5) << i;

    EXPECT_TRUE(actor->CheckCompatible(spec).ok());
    const absl::Status two = actor->CheckCompatible(make_spec(2, false));
    EXPECT_NE(two.message().find("num_hunters"), std::string::npos) << two;
    const absl::Status rel = actor->CheckCompatible(make_spec(h, true));
    EXPECT_NE(rel.message().find("observation[7]"), std::string::npos) << rel;
  }
}

}  // namespace
}  // namespace auvhunt::learner

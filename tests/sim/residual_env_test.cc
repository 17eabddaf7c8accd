// Residual hunters: with a zero residual the episodes are the base's bit for
// bit; the observation carries the base's actions; a residual moves the
// action by scale · a; bad configurations name their field.
#include "sim/residual_env.h"

#include <gtest/gtest.h>

#include "geometry/scenarios.h"
#include "sim/local_batched_env.h"
#include "sim/scripted_policy.h"

namespace auvhunt::sim {
namespace {

std::unique_ptr<LocalBatchedEnv> Env() {
  auto world = *geometry::World::Build(*geometry::LoadScenario("training"));
  BatchConfig batch;
  batch.num_envs = 3;
  batch.seed = 7;
  batch.episode.jitter = true;
  batch.episode.max_steps = 60;
  return *LocalBatchedEnv::Create(world, batch);
}

TEST(ResidualEnvTest, AZeroResidualIsTheBaseBitForBit) {
  auto plain = Env();
  auto inner = Env();
  ResidualConfig config;
  config.base = std::make_shared<ScriptedPolicy>(inner->spec());
  config.base_name = "scripted";
  auto residual = *ResidualEnv::Create(inner.get(), config);
  const int d = plain->spec().observation_size(), h = plain->spec().num_hunters;
  ASSERT_EQ(residual->spec().observation_size(), d + 3);
  EXPECT_EQ(residual->spec().observation.back().name, "base_dpsi");

  ScriptedPolicy scripted(plain->spec());
  BatchStep a, b;
  ASSERT_TRUE(plain->Reset(&a).ok());
  ASSERT_TRUE(residual->Reset(&b).ok());
  std::vector<float> actions, zero(3 * h * 3, 0.0f);
  int ended = 0;
  for (int t = 0; t < 130; ++t) {
    scripted.Act(a, &actions);
    // The observation is the world's, then the base's (clipped) actions.
    for (int r = 0; r < 3 * h; ++r) {
      for (int k = 0; k < d; ++k)
        ASSERT_EQ(a.observation[r * d + k], b.observation[r * (d + 3) + k]);
      for (int k = 0; k < 3; ++k) {
        ASSERT_EQ(b.observation[r * (d + 3) + d + k], std::clamp(actions[r * 3 + k], -1.0f, 1.0f));
      }
    }
    ASSERT_TRUE(plain->Step(actions, &a).ok());
    ASSERT_TRUE(residual->Step(zero, &b).ok());
    ASSERT_EQ(a.reward, b.reward) << t;
    ASSERT_EQ(a.outcome, b.outcome) << t;
    ended += static_cast<int>(a.ended.size());
  }
  EXPECT_GE(ended, 3);  // through auto-resets
}

TEST(ResidualEnvTest, TheResidualMovesTheActionByItsScale) {
  auto inner = Env();
  ResidualConfig config;
  config.base = std::make_shared<RandomPolicy>(inner->spec(), 3);
  config.scale = 0.5;
  auto residual = *ResidualEnv::Create(inner.get(), config);
  auto plain = Env();
  BatchStep s, p;
  ASSERT_TRUE(residual->Reset(&s).ok());
  ASSERT_TRUE(plain->Reset(&p).ok());
  const std::vector<float> base = residual->base_actions();
  std::vector<float> actions(base.size(), -1.0f), moved(base.size());
  for (size_t k = 0; k < base.size(); ++k) moved[k] = std::clamp(base[k] - 0.5f, -1.0f, 1.0f);
  ASSERT_TRUE(residual->Step(actions, &s).ok());
  ASSERT_TRUE(plain->Step(moved, &p).ok());
  const int d = plain->spec().observation_size();
  for (size_t r = 0; r < p.observation.size() / d; ++r) {
    for (int k = 0; k < d; ++k) ASSERT_EQ(p.observation[r * d + k], s.observation[r * (d + 3) + k]);
  }
  actions[0] = NAN;
  EXPECT_EQ(residual->Step(actions, &s).code(), absl::StatusCode::kInvalidArgument);
  actions.pop_back();
  EXPECT_NE(residual->Step(actions, &s).message().find("actions"), std::string::npos);
}

TEST(ResidualEnvTest, BadConfigurationsNameTheField) {
  auto inner = Env();
  ResidualConfig config;
  EXPECT_NE(ResidualEnv::Create(inner.get(), config).status().message().find("residual"),
            std::string::npos);
  config.base = std::make_shared<ScriptedPolicy>(inner->spec());
  for (double scale : {0.0, -0.1, 1.5}) {
    config.scale = scale;
    const absl::Status s = ResidualEnv::Create(inner.get(), config).status();
    EXPECT_NE(s.message().find("residual_scale"), std::string::npos) << scale;
  }
}

}  // namespace
}  // namespace auvhunt::sim

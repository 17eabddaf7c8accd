// The predictor slot: `hold` leaves the delayed observation as it is,
// `oracle` turns it into the no-delay observation, others lie in between.
#include "learner/predicting_env.h"

#include <gtest/gtest.h>

#include <cmath>

#include "geometry/scenarios.h"
#include "learner/group_predictor_factory.h"
#include "sim/local_batched_env.h"
#include "sim/policy.h"

namespace auvhunt::learner {
namespace {

struct Pair {
  std::unique_ptr<sim::LocalBatchedEnv> delayed, instant;
};

Pair MakeEnvs(std::shared_ptr<const geometry::World> world, int latency, int period) {
  sim::BatchConfig c;
  c.num_envs = 3;
  c.seed = 21;
  c.episode.jitter = true;
  c.episode.max_steps = 40;  // several auto-resets within the test
  c.episode.delay.latency = latency;
  c.episode.delay.update_period = period;
  Pair p;
  p.delayed = *sim::LocalBatchedEnv::Create(world, c);
  c.episode.delay.latency = 0;
  c.episode.delay.update_period = 1;
  p.instant = *sim::LocalBatchedEnv::Create(world, c);
  return p;
}

double MaxDifference(const std::vector<float>& a, const std::vector<float>& b) {
  double worst = 0;
  for (size_t i = 0; i < a.size(); ++i) worst = std::max(worst, std::abs(double(a[i]) - b[i]));
  return worst;
}

TEST(PredictingEnvTest, HoldKeepsAndOracleRemovesTheDelay) {
  auto world = *geometry::World::Build(*geometry::LoadScenario("training"));
  for (auto [latency, period] : {std::pair{2, 1}, std::pair{2, 2}, std::pair{4, 1}}) {
    Pair envs = MakeEnvs(world, latency, period);
    Pair raw = MakeEnvs(world, latency, period);
    auto oracle = *PredictingEnv::Create(envs.delayed.get(), "oracle");
    auto hold = *PredictingEnv::Create(raw.delayed.get(), "hold");
    sim::RandomPolicy policy(oracle->spec(), 5);
    sim::BatchStep a, b, c, d;
    ASSERT_TRUE(oracle->Reset(&a).ok());
    ASSERT_TRUE(envs.instant->Reset(&b).ok());
    ASSERT_TRUE(hold->Reset(&c).ok());
    Pair plain = MakeEnvs(world, latency, period);
    sim::LocalBatchedEnv& twin = *plain.delayed;
    ASSERT_TRUE(twin.Reset(&d).ok());
    std::vector<float> actions;
    int ended = 0;
    for (int t = 0; t < 100; ++t) {
      policy.Act(a, &actions);
      ASSERT_TRUE(oracle->Step(actions, &a).ok());
      ASSERT_TRUE(envs.instant->Step(actions, &b).ok());
      ASSERT_TRUE(hold->Step(actions, &c).ok());
      ASSERT_TRUE(twin.Step(actions, &d).ok());
      EXPECT_LT(MaxDifference(a.observation, b.observation), 2e-5) << "L=" << latency << " t=" << t;
      EXPECT_LT(MaxDifference(c.observation, d.observation), 2e-5) << "hold changed it, t=" << t;
      if (!a.ended.empty()) {
        EXPECT_LT(MaxDifference(a.final_observation, b.final_observation), 2e-5);
        ended += a.ended.size();
      }
    }
    EXPECT_GT(ended, 0) << "auto-resets were exercised";
    // The slot's own account of the error the policy saw.
    EXPECT_GT(oracle->stats().position_error_count, 0);
    EXPECT_LT(oracle->stats().mean_position_error(), 1e-9);
    EXPECT_GT(hold->stats().mean_position_error(), 0.1);
  }
}

TEST(PredictingEnvTest, NeedsTheGlobalStateAndAKnownPredictor) {
  auto world = *geometry::World::Build(*geometry::LoadScenario("training"));
  sim::BatchConfig c;
  c.global_state = false;
  auto env = *sim::LocalBatchedEnv::Create(world, c);
  EXPECT_FALSE(PredictingEnv::Create(env.get(), "tarot").ok());
  auto wrapped = *PredictingEnv::Create(env.get(), "dead_reckoning");
  sim::BatchStep step;
  const absl::Status s = wrapped->Reset(&step);
  EXPECT_EQ(s.code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(s.message().find("global state"), std::string::npos);
}

// The learned predictors see only pairs that have arrived: the newer state
// of every pair fed to the model is at least L steps old when it is fed.
TEST(PredictingEnvTest, LearnedPredictorsTrainOnlyOnArrivedPairs) {
  auto world = *geometry::World::Build(*geometry::LoadScenario("training"));
  for (int latency : {2, 4}) {
    Pair envs = MakeEnvs(world, latency, 1);
    GroupPredictorConfig config;
    config.kind = "mlp";
    config.hidden = 16;
    config.batch_size = 16;
    GroupPredictorUse use;
    use.model = std::shared_ptr<GroupPredictor>(*MakeGroupPredictor(config));
    auto env = *PredictingEnv::Create(envs.delayed.get(), "mlp", use);
    sim::RandomPolicy policy(env->spec(), 3);
    sim::BatchStep step;
    ASSERT_TRUE(env->Reset(&step).ok());
    std::vector<float> actions;
    for (int t = 0; t < 100; ++t) {
      policy.Act(step, &actions);
      ASSERT_TRUE(env->Step(actions, &step).ok());
    }
    const PredictionStats& stats = env->stats();
    EXPECT_GT(stats.pairs_added, 100);
    EXPECT_EQ(stats.pairs_added, use.model->num_pairs());
    EXPECT_GE(stats.min_pair_age, latency);
    EXPECT_GT(stats.predictions, 0);
    EXPECT_EQ(stats.accepted, stats.predictions);  // mlp always answers
    EXPECT_GT(use.model->num_train_steps(), 0);

    // Frozen: predictions go on, nothing more is fed or trained.
    env->set_learning(false);
    const int64_t pairs = stats.pairs_added, trained = use.model->num_train_steps();
    for (int t = 0; t < 10; ++t) {
      policy.Act(step, &actions);
      ASSERT_TRUE(env->Step(actions, &step).ok());
    }
    EXPECT_EQ(env->stats().pairs_added, pairs);
    EXPECT_EQ(use.model->num_train_steps(), trained);
  }
}

TEST(PredictingEnvTest, LearnedPredictorsNeedAModelOfTheRightSize) {
  auto world = *geometry::World::Build(*geometry::LoadScenario("training"));
  Pair envs = MakeEnvs(world, 2, 1);
  auto missing = PredictingEnv::Create(envs.delayed.get(), "ssig");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("model"), std::string::npos);
  GroupPredictorConfig config;
  config.kind = "mlp";
  config.state_dim = 14;  // two hunters, not six
  GroupPredictorUse use;
  use.model = std::shared_ptr<GroupPredictor>(*MakeGroupPredictor(config));
  auto wrong = PredictingEnv::Create(envs.delayed.get(), "mlp", use);
  ASSERT_FALSE(wrong.ok());
  EXPECT_NE(wrong.status().message().find("state_dim"), std::string::npos);
  config.state_dim = 42;
  use.model = std::shared_ptr<GroupPredictor>(*MakeGroupPredictor(config));
  Pair periodic = MakeEnvs(world, 2, 2);
  auto period = PredictingEnv::Create(periodic.delayed.get(), "mlp", use);
  ASSERT_FALSE(period.ok());
  EXPECT_NE(period.status().message().find("update_period"), std::string::npos);
  sim::BatchConfig lossy;
  lossy.episode.delay.loss_probability = 0.1;
  auto lossy_env = *sim::LocalBatchedEnv::Create(world, lossy);
  auto lossy_model = PredictingEnv::Create(lossy_env.get(), "mlp", use);
  ASSERT_FALSE(lossy_model.ok());
  EXPECT_NE(lossy_model.status().message().find("loss_probability"), std::string::npos);
}

// On a lossy channel every link holds its own step: the per-link predictors
// follow the information ages, so `hold` reproduces the episode's own view
// and `oracle` still removes the delay, in final observations too.
TEST(PredictingEnvTest, PerLinkPredictorsFollowALossyChannel) {
  auto world = *geometry::World::Build(*geometry::LoadScenario("training"));
  sim::BatchConfig c;
  c.num_envs = 3;
  c.seed = 33;
  c.episode.jitter = true;
  c.episode.max_steps = 40;
  c.episode.delay.loss_probability = 0.4;
  c.episode.delay.extra_latency_max = 2;
  auto lossy_a = *sim::LocalBatchedEnv::Create(world, c);
  auto lossy_b = *sim::LocalBatchedEnv::Create(world, c);
  auto lossy_c = *sim::LocalBatchedEnv::Create(world, c);
  sim::BatchConfig instant_config = c;
  instant_config.episode.delay = sim::DelayConfig{0, 1, sim::Warmup::kTrue};
  auto instant = *sim::LocalBatchedEnv::Create(world, instant_config);
  auto hold = *PredictingEnv::Create(lossy_a.get(), "hold");
  auto oracle = *PredictingEnv::Create(lossy_b.get(), "oracle");
  auto kalman = *PredictingEnv::Create(lossy_c.get(), "kalman");
  auto raw = *sim::LocalBatchedEnv::Create(world, c);
  sim::RandomPolicy policy(hold->spec(), 9);
  sim::BatchStep a, b, k, r, i;
  ASSERT_TRUE(hold->Reset(&a).ok());
  ASSERT_TRUE(oracle->Reset(&b).ok());
  ASSERT_TRUE(kalman->Reset(&k).ok());
  ASSERT_TRUE(raw->Reset(&r).ok());
  ASSERT_TRUE(instant->Reset(&i).ok());
  std::vector<float> actions;
  int ended = 0;
  for (int t = 0; t < 100; ++t) {
    policy.Act(a, &actions);
    ASSERT_TRUE(hold->Step(actions, &a).ok());
    ASSERT_TRUE(oracle->Step(actions, &b).ok());
    ASSERT_TRUE(kalman->Step(actions, &k).ok());
    ASSERT_TRUE(raw->Step(actions, &r).ok());
    ASSERT_TRUE(instant->Step(actions, &i).ok());
    EXPECT_LT(MaxDifference(a.observation, r.observation), 2e-5) << "t=" << t;
    EXPECT_LT(MaxDifference(b.observation, i.observation), 2e-5) << "t=" << t;
    if (!a.ended.empty()) {
      EXPECT_LT(MaxDifference(a.final_observation, r.final_observation), 2e-5);
      EXPECT_LT(MaxDifference(b.final_observation, i.final_observation), 2e-5);
      ended += a.ended.size();
    }
  }
  EXPECT_GT(ended, 0);
  EXPECT_LT(oracle->stats().mean_position_error(), 1e-9);
  EXPECT_GT(hold->stats().mean_position_error(), 0.1);
  EXPECT_LT(kalman->stats().mean_position_error(), hold->stats().mean_position_error());
}

}  // namespace
}  // namespace auvhunt::learner

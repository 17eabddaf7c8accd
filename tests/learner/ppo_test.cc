// The on-policy learner's arithmetic against hand-computed values, the agent's
// log-probabilities and losses against those references, and a short MAPPO
// run: metrics, checkpoints, exported actors, resume.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "geometry/scenarios.h"
#include "learner/checkpoint.h"
#include "learner/exported_actor.h"
#include "learner/mappo_agent.h"
#include "learner/ppo_math.h"
#include "learner/trainer.h"
#include "sim/local_batched_env.h"

namespace auvhunt::learner {
namespace {

namespace fs = std::filesystem;

TEST(GaeTest, MatchesHandComputedValuesAcrossEpisodeEnds) {
  // One stream, four steps, γ 0.5, λ 0.5: step 1 ends by the time limit
  // (bootstraps from the final state's 10), step 2 starts the next episode
  // and step 3 is the rollout's last (bootstraps from 4).
  GaeInputs in;
  in.steps = 4;
  in.streams = 1;
  in.gamma = 0.5;
  in.lambda = 0.5;
  in.reward = {1, 2, 3, 4};
  in.value = {0.5f, 1, 2, 3};
  in.next_value = {1, 10, 3, 4};
  in.terminated = {0, 0, 0, 0};
  in.ended = {0, 1, 0, 0};
  std::vector<float> adv, ret;
  ComputeGae(in, &adv, &ret);
  const double d3 = 4 + 0.5 * 4 - 3;    // 3
  const double d2 = 3 + 0.5 * 3 - 2;    // 2.5
  const double d1 = 2 + 0.5 * 10 - 1;   // 6: the chain stops here
  const double d0 = 1 + 0.5 * 1 - 0.5;  // 1
  const double a3 = d3, a2 = d2 + 0.25 * a3, a1 = d1, a0 = d0 + 0.25 * a1;
  EXPECT_NEAR(adv[3], a3, 1e-6);
  EXPECT_NEAR(adv[2], a2, 1e-6);
  EXPECT_NEAR(adv[1], a1, 1e-6);
  EXPECT_NEAR(adv[0], a0, 1e-6);
  EXPECT_NEAR(ret[0], a0 + 0.5, 1e-6);
  EXPECT_NEAR(ret[1], a1 + 1, 1e-6);
}

TEST(GaeTest, TerminalStepsDoNotBootstrap) {
  GaeInputs in;
  in.steps = 2;
  in.streams = 2;
  in.gamma = 0.9;
  in.lambda = 1.0;
  in.reward = {0, 0, 1, 1};  // [t][j]
  in.value = {0, 0, 0, 0};
  in.next_value = {0, 0, 100, 100};  // stream 0 terminated at t = 1: its 100 is ignored
  in.terminated = {0, 0, 1, 0};
  in.ended = {0, 0, 1, 0};
  std::vector<float> adv, ret;
  ComputeGae(in, &adv, &ret);
  EXPECT_NEAR(adv[2], 1.0, 1e-6);
  EXPECT_NEAR(adv[3], 1.0 + 0.9 * 100, 1e-5);
  EXPECT_NEAR(adv[0], 0.9 * 1.0, 1e-6);
  EXPECT_NEAR(adv[1], 0.9 * (1.0 + 90), 1e-4);
}

TEST(ValueNormTest, TracksTheTargetsMoments) {
  ValueNorm norm(0.5);
  norm.Update({1, 3});  // mean 2, mean square 5
  EXPECT_NEAR(norm.mean(), 2.0, 1e-9);
  EXPECT_NEAR(norm.stddev(), 1.0, 1e-9);
  norm.Update({5, 5});  // debiased: (0.25·2 + 0.5·5) / 0.75 = 4
  EXPECT_NEAR(norm.mean(), 4.0, 1e-9);
  EXPECT_NEAR(norm.Denormalize(norm.Normalize(7.0f)), 7.0f, 1e-5);
  ValueNorm copy(0.5);
  ASSERT_TRUE(copy.Restore(norm.Save()).ok());
  EXPECT_DOUBLE_EQ(copy.mean(), norm.mean());
  EXPECT_FALSE(copy.Restore("nan 1").ok());
}

TEST(PpoMathTest, ClippedSurrogateAndHuberByHand) {
  // ρ 1.5, A 2 → min(3, 1.2·2) = 2.4; ρ 0.5, A −1 → min(−0.5, −0.8) = −0.8.
  EXPECT_NEAR(ClippedSurrogateLoss({1.5f, 0.5f}, {2, -1}, 0.2), -(2.4 - 0.8) / 2, 1e-6);
  EXPECT_NEAR(HuberLoss({1.0f, 20.0f}, 10.0), (0.5 + 10 * (20 - 5)) / 2, 1e-9);
  const float u[3] = {0, 1, -1}, mean[3] = {0, 0, 0}, log_std[3] = {0, 0, std::log(2.0f)};
  const double expect = -0.5 * (0 + 1 + 0.25) - std::log(2.0) - 1.5 * std::log(2 * M_PI);
  EXPECT_NEAR(GaussianLogProb(u, mean, log_std, 3), expect, 1e-6);
}

PpoBatch RandomBatch(int rows, int obs_dim, int value_dim, MappoAgent* agent) {
  PpoBatch b;
  b.size = rows;
  std::mt19937 rng(3);
  std::normal_distribution<float> n(0, 1);
  b.obs.resize(rows * obs_dim);
  for (auto& x : b.obs) x = n(rng);
  b.value_in.resize(rows * value_dim);
  for (auto& x : b.value_in) x = n(rng);
  std::vector<float> actions;
  // Samples of the agent's own policy, as a rollout stores them (rows / 2
  // "envs" of two hunters).
  agent->Sample(b.obs, rows / 2, &b.u, &b.log_prob, &actions);
  b.advantage.resize(rows);
  b.ret.resize(rows);
  for (int r = 0; r < rows; ++r) {
    b.advantage[r] = n(rng);
    b.ret[r] = 3 * n(rng) + 1;
  }
  return b;
}

TEST(MappoAgentTest, LogProbabilitiesAreTheGaussiansOfThePreTanhSample) {
  MappoConfig c;
  c.hidden = 16;
  c.initial_log_std = -0.3;
  MappoAgent agent(2, 5, 7, c, 1);
  PpoBatch b = RandomBatch(8, 5, 7, &agent);
  std::vector<float> mean, log_std;
  agent.Distribution(b.obs, 8, &mean, &log_std);
  ASSERT_EQ(log_std.size(), 3u);
  EXPECT_NEAR(log_std[0], -0.3, 1e-6);
  for (int r = 0; r < 8; ++r) {
    EXPECT_NEAR(b.log_prob[r], GaussianLogProb(&b.u[3 * r], &mean[3 * r], log_std.data(), 3), 1e-4);
  }
  // At the policy that sampled them every ratio is 1: the surrogate is
  // −mean(normalised A) = 0, nothing is clipped, the entropy is the Gaussian's.
  const PpoStats s = agent.Losses(b);
  EXPECT_NEAR(s.policy_loss, 0.0, 1e-5);
  EXPECT_NEAR(s.clip_fraction, 0.0, 1e-9);
  EXPECT_NEAR(s.entropy, GaussianEntropy(log_std.data(), 3), 1e-5);
  // Deterministic actions are tanh of the mean.
  std::vector<float> a;
  agent.Act(b.obs, 4, true, &a);
  for (int k = 0; k < 24; ++k) EXPECT_NEAR(a[k], std::tanh(mean[k]), 1e-6);
}

TEST(MappoAgentTest, LearningMovesTowardsPositiveAdvantages) {
  MappoConfig c;
  c.hidden = 32;
  c.epochs = 10;
  c.minibatches = 1;
  c.entropy_coef = 0.0;
  c.lr = 1e-2;  // large steps, so later epochs meet the clip
  MappoAgent agent(2, 5, 7, c, 2);
  PpoBatch b = RandomBatch(256, 5, 7, &agent);
  // Rows whose first sampled number is above its mean are good.
  std::vector<float> mean, log_std;
  agent.Distribution(b.obs, 256, &mean, &log_std);
  for (int r = 0; r < 256; ++r) b.advantage[r] = b.u[3 * r] > mean[3 * r] ? 1.0f : -1.0f;
  const double before = agent.ParameterChecksum();
  const PpoStats s = *agent.Learn(b);
  EXPECT_NE(agent.ParameterChecksum(), before);
  EXPECT_GT(s.clip_fraction, 0.0);  // the ratio moved past the clip in later epochs
  EXPECT_EQ(agent.num_updates(), 10);
  const PpoStats after = agent.Losses(b);
  EXPECT_LT(after.policy_loss, 0.0);  // the surrogate improved from 0
}

// A loaded agent steps with the learning rate it is configured with, not the
// saved optimiser's: a resume may lower it.
TEST(MappoAgentTest, ALoadedAgentStepsWithItsOwnLearningRate) {
  MappoConfig fast;
  fast.hidden = 16;
  fast.lr = 1e-2;
  const fs::path dir = fs::temp_directory_path() / "auvhunt_mappo_lr_test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  MappoAgent saved(2, 5, 7, fast, 3);
  ASSERT_TRUE(saved.Save(dir.string()).ok());
  MappoConfig slow = fast;
  slow.lr = 1e-9;
  MappoAgent agent(2, 5, 7, slow, 4);
  ASSERT_TRUE(agent.Load(dir.string()).ok());
  PpoBatch b = RandomBatch(64, 5, 7, &agent);
  const double before = agent.ParameterChecksum();
  ASSERT_TRUE(agent.Learn(b).ok());
  EXPECT_NEAR(agent.ParameterChecksum(), before, 1e-4);
  MappoAgent quick(2, 5, 7, fast, 4);
  ASSERT_TRUE(quick.Load(dir.string()).ok());
  ASSERT_TRUE(quick.Learn(b).ok());
  EXPECT_GT(std::abs(quick.ParameterChecksum() - before), 1e-2);
  fs::remove_all(dir);
}

struct MappoSetup {
  std::shared_ptr<const geometry::World> world =
      *geometry::World::Build(*geometry::LoadScenario("training"));
  sim::BatchConfig batch(int envs) const {
    sim::BatchConfig c;
    c.num_envs = envs;
    c.episode.max_steps = 20;
    c.episode.jitter = true;
    c.episode.reward = sim::RewardPreset::kTeam;
    return c;
  }
  TrainConfig train(const std::string& dir) const {
    TrainConfig t;
    t.algorithm = Algorithm::kMappo;
    t.out_dir = dir;
    t.scenario = "training";
    t.progress = false;
    t.eval_episodes = 4;
    t.mappo.hidden = 16;
    t.mappo.rollout_steps = 20;
    t.mappo.epochs = 2;
    t.mappo.minibatches = 2;
    t.mappo.env_steps = 80;
    t.mappo.eval_every_steps = 40;
    t.mappo.checkpoint_every_steps = 40;
    t.episode = batch(1).episode;
    t.capture = world->layout().capture;
    return t;
  }
};

TEST(OnPolicyTrainerTest, WritesMetricsCheckpointsAndActorsAndResumesExactly) {
  MappoSetup s;
  const fs::path dir = fs::path(testing::TempDir()) / "mappo_run";
  const fs::path whole = fs::path(testing::TempDir()) / "mappo_whole";
  fs::remove_all(dir);
  fs::remove_all(whole);
  // One env, rollouts of max_steps: every checkpoint falls between episodes.
  auto eval = *sim::LocalBatchedEnv::Create(s.world, s.batch(2));
  {
    auto env = *sim::LocalBatchedEnv::Create(s.world, s.batch(1));
    TrainConfig t = s.train(whole.string());
    auto r = TrainOnPolicy(env.get(), eval.get(), t);
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_EQ(r->env_steps, 80);
    EXPECT_EQ(r->episodes, 4);
  }
  {
    auto env = *sim::LocalBatchedEnv::Create(s.world, s.batch(1));
    TrainConfig t = s.train(dir.string());
    t.mappo.env_steps = 40;
    ASSERT_TRUE(TrainOnPolicy(env.get(), eval.get(), t).ok());
  }
  {
    auto next = CheckpointNextEpisode(dir.string());
    ASSERT_TRUE(next.ok());
    EXPECT_EQ(*next, 2);
    sim::BatchConfig b = s.batch(1);
    b.seed += *next;
    auto env = *sim::LocalBatchedEnv::Create(s.world, b);
    TrainConfig t = s.train(dir.string());
    t.resume = true;
    auto r = TrainOnPolicy(env.get(), eval.get(), t);
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_EQ(r->env_steps, 80);
  }
  auto read = [](const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  auto ckpt = LatestCheckpoint(dir.string());
  auto ckpt_whole = LatestCheckpoint(whole.string());
  ASSERT_TRUE(ckpt.ok() && ckpt_whole.ok());
  EXPECT_EQ(read(fs::path(*ckpt) / "actors.bin"), read(fs::path(*ckpt_whole) / "actors.bin"));
  // The exported actors load without torch and act as the scenario asks.
  auto actor = ExportedActor::Load(*ckpt);
  ASSERT_TRUE(actor.ok()) << actor.status();
  EXPECT_EQ(actor->info().algorithm, "mappo");
  EXPECT_TRUE(actor->CheckCompatible(eval->spec()).ok());
  EXPECT_LT(fs::file_size(fs::path(*ckpt) / "replay.bin"), 4096u);  // no replay kept
  std::ifstream metrics(dir / "metrics.csv");
  std::string header;
  std::getline(metrics, header);
  EXPECT_EQ(header.rfind("episode,seed_episode,outcome", 0), 0u);
  int rows = 0;
  for (std::string line; std::getline(metrics, line);) ++rows;
  EXPECT_EQ(rows, 4);
}

TEST(OnPolicyTrainerTest, CurriculumLevelsAreTrainingOnly) {
  MappoSetup s;
  const fs::path dir = fs::path(testing::TempDir()) / "mappo_curriculum";
  fs::remove_all(dir);
  auto env = *sim::LocalBatchedEnv::Create(s.world, s.batch(2));
  auto eval = *sim::LocalBatchedEnv::Create(s.world, s.batch(2));
  TrainConfig t = s.train(dir.string());
  auto ladder = DefaultCaptureLadder();
  t.curriculum = std::make_shared<const CurriculumConfig>(ladder);
  auto r = TrainOnPolicy(env.get(), eval.get(), t);
  ASSERT_TRUE(r.ok()) << r.status();
  std::ifstream metrics(dir / "metrics.csv");
  std::string header, row;
  std::getline(metrics, header);
  EXPECT_NE(header.find(",level"), std::string::npos);
  ASSERT_TRUE(std::getline(metrics, row));
  EXPECT_EQ(row.substr(row.rfind(',') + 1), "0");
  // The exported actors record no level: they are evaluated under the
  // scenario's rule (their spec is the env's, which has no difficulty).
  auto actor = ExportedActor::Load(*LatestCheckpoint(dir.string()));
  ASSERT_TRUE(actor.ok());
  EXPECT_TRUE(actor->CheckCompatible(eval->spec()).ok());
  // Resuming without the ladder is refused by name.
  TrainConfig again = s.train(dir.string());
  again.resume = true;
  again.mappo.env_steps = 200;
  auto refused = TrainOnPolicy(env.get(), eval.get(), again);
  EXPECT_FALSE(refused.ok());
  EXPECT_NE(refused.status().message().find("--curriculum"), std::string::npos);

  // Fine-tuning (the finetune protocol) goes on with PPO on the full task,
  // with the settings the checkpoint records: no level, and a team that moved.
  auto tc = ReadTrainConfig(dir.string() + "/checkpoints/" + [&] {
    std::ifstream latest(dir / "latest");
    std::string name;
    std::getline(latest, name);
    return name;
  }());
  ASSERT_TRUE(tc.ok()) << tc.status();
  EXPECT_EQ(tc->algorithm, Algorithm::kMappo);
  EXPECT_EQ(tc->mappo.rollout_steps, 20);
  tc->out_dir = (dir / "finetune-training").string();
  tc->progress = false;
  tc->capture = s.world->layout().capture;
  tc->episode = s.batch(2).episode;
  auto tuned = Finetune(env.get(), dir.string(), 3, *tc);
  ASSERT_TRUE(tuned.ok()) << tuned.status();
  EXPECT_EQ(tuned->summaries.size(), 3u);
  EXPECT_GT(tuned->updates, 0);
  std::ifstream rows(dir / "finetune-training" / "finetune.csv");
  std::string finetune_header;
  std::getline(rows, finetune_header);
  EXPECT_EQ(finetune_header.find(",level"), std::string::npos);
  auto read = [](const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  const std::string before = read(fs::path(*LatestCheckpoint(dir.string())) / "actors.bin");
  const std::string after = read(dir / "finetune-training" / "actors" / "actors.bin");
  EXPECT_FALSE(after.empty());
  EXPECT_NE(before, after);
}

TEST(OnPolicyTrainerTest, RefusesHelpFromTheScriptedHunters) {
  TrainConfig t;
  t.algorithm = Algorithm::kMappo;
  t.out_dir = "unused";
  t.residual_base = "scripted";
  EXPECT_NE(t.Validate().message().find("from scratch"), std::string::npos);
  t.residual_base.clear();
  t.mappo.clip = 2;
  EXPECT_NE(t.Validate().message().find("clip"), std::string::npos);
}

}  // namespace
}  // namespace auvhunt::learner

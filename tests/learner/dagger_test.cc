// DAgger: the expert labels every observation of the learner's own episodes;
// the learner acts; the replay (and so every imitation update) holds the
// labels; the run's checkpoints name the expert and refuse to be resumed
// without it.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "absl/strings/str_split.h"
#include "geometry/scenarios.h"
#include "learner/checkpoint.h"
#include "learner/replay_buffer.h"
#include "learner/trainer.h"
#include "nlohmann/json.hpp"
#include "sim/local_batched_env.h"

namespace auvhunt::learner {
namespace {

namespace fs = std::filesystem;
constexpr float kExpertAction = 0.25f;

// An expert that always asks for the same action, counting its calls.
struct ConstantExpert : sim::Policy {
  int calls = 0;
  int num_hunters = 0;
  void Act(const sim::BatchStep& step, std::vector<float>* actions) override {
    ++calls;
    actions->assign(step.episode.size() * num_hunters * 3, kExpertAction);
  }
};

// Counts the steps and how many executed actions were the expert's.
class CountingEnv : public sim::BatchedEnv {
 public:
  explicit CountingEnv(sim::BatchedEnv* inner) : inner_(inner) {}
  const sim::EnvSpec& spec() const override { return inner_->spec(); }
  int num_envs() const override { return inner_->num_envs(); }
  absl::Status Reset(sim::BatchStep* out) override { return inner_->Reset(out); }
  absl::Status ResetEnvs(const std::vector<int>& envs, sim::BatchStep* out) override {
    return inner_->ResetEnvs(envs, out);
  }
  absl::Status Step(const std::vector<float>& actions, sim::BatchStep* out) override {
    ++steps;
    for (float a : actions) expert_like += a == kExpertAction;
    total += static_cast<int64_t>(actions.size());
    return inner_->Step(actions, out);
  }
  int steps = 0;
  int64_t expert_like = 0, total = 0;

 private:
  sim::BatchedEnv* inner_;
};

struct DaggerSetup {
  std::shared_ptr<const geometry::World> world =
      *geometry::World::Build(*geometry::LoadScenario("training"));
  sim::BatchConfig batch() const {
    sim::BatchConfig c;
    c.num_envs = 2;
    c.episode.max_steps = 15;
    c.episode.jitter = true;
    return c;
  }
  TrainConfig train(const std::string& dir, int episodes) const {
    TrainConfig t;
    t.out_dir = dir;
    t.episodes = episodes;
    t.warmup_steps = 1000;  // DAgger has no warm-up: the learner acts at once
    t.updates_per_step = 0.5;
    t.replay_capacity = 1000;
    t.checkpoint_every = 0;
    t.eval_every = 0;
    t.progress = false;
    t.sac.hidden = 16;
    t.sac.batch_size = 16;
    t.scenario = "training";
    t.episode = batch().episode;
    return t;
  }
  // Two episodes of DAgger on `expert` (recorded as `name`) into `dir`.
  absl::Status TrainTwoEpisodes(const std::string& dir,
                                const std::shared_ptr<ConstantExpert>& expert,
                                const std::string& name = "constant") const {
    auto env = *sim::LocalBatchedEnv::Create(world, batch());
    expert->num_hunters = env->spec().num_hunters;
    TrainConfig config = train(dir, 2);
    config.dagger.expert = expert;
    config.dagger.expert_name = name;
    return Train(env.get(), nullptr, config).status();
  }
};

TEST(DaggerTest, TheLearnerActsAndTheReplayHoldsTheExpertsLabels) {
  DaggerSetup s;
  auto world_env = *sim::LocalBatchedEnv::Create(s.world, s.batch());
  CountingEnv env(world_env.get());
  auto expert = std::make_shared<ConstantExpert>();
  expert->num_hunters = env.spec().num_hunters;
  const std::string dir = ::testing::TempDir() + "/dagger_run";
  fs::remove_all(dir);
  TrainConfig config = s.train(dir, 6);
  config.dagger.expert = expert;
  config.dagger.expert_name = "constant";
  auto result = Train(&env, nullptr, config);
  ASSERT_TRUE(result.ok()) << result.status();

  EXPECT_EQ(expert->calls, env.steps);  // every step, so its memory stays current
  EXPECT_EQ(env.expert_like, 0) << "the learner's own (sampled) actions are executed";
  EXPECT_GT(result->updates, 0) << "imitation updates from the first step, no warm-up";

  const std::string ckpt = *LatestCheckpoint(dir);
  ReplayBuffer replay(config.replay_capacity, env.spec().num_hunters, env.spec().observation_size(),
                      env.spec().global_state_size());
  ASSERT_TRUE(replay.Load(ckpt + "/replay.bin").ok());
  ASSERT_GT(replay.size(), 0);
  std::mt19937_64 rng(3);
  TransitionBatch batch;
  replay.Sample(64, &rng, &batch);
  for (float a : batch.action) ASSERT_FLOAT_EQ(a, kExpertAction);

  std::ifstream in(ckpt + "/state.json");
  const nlohmann::json state = nlohmann::json::parse(in);
  EXPECT_EQ(state.at("dagger"), "constant") << state.dump();
}

TEST(DaggerTest, WithSacTheReplayKeepsTheExecutedActionsAndTheLabelsBesideThem) {
  DaggerSetup s;
  auto world_env = *sim::LocalBatchedEnv::Create(s.world, s.batch());
  CountingEnv env(world_env.get());
  auto expert = std::make_shared<ConstantExpert>();
  expert->num_hunters = env.spec().num_hunters;
  const std::string dir = ::testing::TempDir() + "/dagger_sac_run";
  fs::remove_all(dir);
  TrainConfig config = s.train(dir, 6);
  config.warmup_steps = 20;
  config.dagger.expert = expert;
  config.dagger.expert_name = "constant";
  config.dagger.sac = true;
  config.demos.bc_weight = 1.0;
  auto result = Train(&env, nullptr, config);
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_EQ(expert->calls, env.steps);
  EXPECT_GT(result->updates, 0);

  const std::string ckpt = *LatestCheckpoint(dir);
  const auto& spec = env.spec();
  ReplayBuffer replay(config.replay_capacity, spec.num_hunters, spec.observation_size(),
                      spec.global_state_size(), /*labelled=*/true);
  ASSERT_TRUE(replay.Load(ckpt + "/replay.bin").ok());
  std::mt19937_64 rng(3);
  TransitionBatch batch;
  replay.Sample(64, &rng, &batch);
  ASSERT_EQ(batch.label.size(), batch.action.size());
  for (float a : batch.label) ASSERT_FLOAT_EQ(a, kExpertAction);
  int executed_like_label = 0;
  for (float a : batch.action) executed_like_label += a == kExpertAction;
  EXPECT_EQ(executed_like_label, 0) << "the replay's actions are the executed ones";
  ReplayBuffer unlabelled(config.replay_capacity, spec.num_hunters, spec.observation_size(),
                          spec.global_state_size());
  const absl::Status refused = unlabelled.Load(ckpt + "/replay.bin");
  EXPECT_NE(refused.message().find("expert labels"), std::string::npos) << refused;

  TrainConfig no_weight = config;
  no_weight.demos.bc_weight = 0.0;
  EXPECT_NE(no_weight.Validate().message().find("bc_weight"), std::string::npos);
}

TEST(DaggerTest, ResumingWithoutTheExpertIsRefusedNamingDagger) {
  DaggerSetup s;
  const std::string dir = ::testing::TempDir() + "/dagger_resume";
  fs::remove_all(dir);
  auto expert = std::make_shared<ConstantExpert>();
  ASSERT_TRUE(s.TrainTwoEpisodes(dir, expert).ok());
  auto env = *sim::LocalBatchedEnv::Create(s.world, s.batch());
  TrainConfig again = s.train(dir, 4);
  again.resume = true;
  auto result = Train(env.get(), nullptr, again);
  ASSERT_FALSE(result.ok());
  EXPECT_NE(result.status().message().find("dagger"), std::string::npos) << result.status();
}

// A checkpoint written before the hunters' renames names its expert by the
// earlier name ("scripted"); a run naming it by today's resumes from it.
TEST(DaggerTest, ACheckpointNamingItsExpertByTheEarlierNameResumes) {
  DaggerSetup s;
  const std::string dir = ::testing::TempDir() + "/dagger_earlier_name";
  fs::remove_all(dir);
  auto expert = std::make_shared<ConstantExpert>();
  ASSERT_TRUE(s.TrainTwoEpisodes(dir, expert, "scripted-v1").ok());
  const std::string state_path = *LatestCheckpoint(dir) + "/state.json";
  nlohmann::json state = nlohmann::json::parse(std::ifstream(state_path));
  ASSERT_EQ(state.at("dagger"), "scripted-v1");
  state["dagger"] = "scripted";
  std::ofstream(state_path) << state.dump(2);
  auto env = *sim::LocalBatchedEnv::Create(s.world, s.batch());
  TrainConfig again = s.train(dir, 4);
  again.resume = true;
  again.dagger.expert = expert;
  again.dagger.expert_name = "scripted-v1";
  const auto resumed = Train(env.get(), nullptr, again);
  EXPECT_TRUE(resumed.ok()) << resumed.status();
  // Another expert is still refused.
  again.dagger.expert_name = "scripted-v2";
  auto env2 = *sim::LocalBatchedEnv::Create(s.world, s.batch());
  const auto other = Train(env2.get(), nullptr, again);
  ASSERT_FALSE(other.ok());
  EXPECT_NE(other.status().message().find("dagger"), std::string::npos) << other.status();
}

// Fine-tuning a DAgger checkpoint keeps its rule: the expert labels the test
// episodes and the actors imitate (its critics were never trained, so SAC
// updates would start from random critics); without the expert it is refused.
TEST(DaggerTest, FineTuningKeepsImitatingTheExpert) {
  DaggerSetup s;
  const std::string dir = ::testing::TempDir() + "/dagger_finetune";
  fs::remove_all(dir);
  auto expert = std::make_shared<ConstantExpert>();
  ASSERT_TRUE(s.TrainTwoEpisodes(dir, expert).ok());
  const std::string ckpt = *LatestCheckpoint(dir);
  auto saved = ReadTrainConfig(ckpt);
  ASSERT_TRUE(saved.ok()) << saved.status();
  EXPECT_EQ(saved->dagger.expert_name, "constant");
  saved->out_dir = dir + "/finetune";
  saved->checkpoint_every = 0;
  saved->progress = false;
  saved->episode = s.batch().episode;

  auto world_env = *sim::LocalBatchedEnv::Create(s.world, s.batch());
  CountingEnv env(world_env.get());
  auto refused = Finetune(&env, dir, 2, *saved);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.status().message().find("DAgger"), std::string::npos) << refused.status();

  expert->calls = 0;
  saved->dagger.expert = expert;
  auto result = Finetune(&env, dir, 4, *saved);
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_GE(result->summaries.size(), 4u);
  EXPECT_EQ(expert->calls, env.steps);
  EXPECT_EQ(env.expert_like, 0) << "the learner's own actions are executed";
  EXPECT_GT(result->updates, 0);

  std::ifstream csv(dir + "/finetune/finetune.csv");
  std::string line;
  ASSERT_TRUE(std::getline(csv, line));
  std::vector<std::string> header = absl::StrSplit(line, ',');
  const auto column = std::find(header.begin(), header.end(), "critic_loss") - header.begin();
  ASSERT_LT(column, static_cast<int64_t>(header.size()));
  int rows = 0;
  while (std::getline(csv, line)) {
    std::vector<std::string> cells = absl::StrSplit(line, ',');
    EXPECT_EQ(std::stod(cells.at(column)), 0.0) << "no critic update while imitating: " << line;
    ++rows;
  }
  EXPECT_EQ(rows, static_cast<int>(result->summaries.size()));
}

TEST(DaggerTest, NotWithAGuideOrAResidual) {
  DaggerSetup s;
  TrainConfig config = s.train(::testing::TempDir() + "/dagger_bad", 2);
  config.dagger.expert = std::make_shared<ConstantExpert>();
  config.dagger.expert_name = "constant";
  TrainConfig guided = config;
  guided.jump_start.guide = std::make_shared<ConstantExpert>();
  EXPECT_NE(guided.Validate().message().find("dagger"), std::string::npos);
  TrainConfig residual = config;
  residual.residual_base = "scripted";
  EXPECT_NE(residual.Validate().message().find("dagger"), std::string::npos);
  EXPECT_TRUE(config.Validate().ok());
}

}  // namespace
}  // namespace auvhunt::learner

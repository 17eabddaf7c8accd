// SAC learns: two hunters trained for a fixed number of episodes (so a
// fixed number of transitions and updates, whatever the machine's speed)
// catch a fleeing evader that the untrained networks never catch.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "geometry/scenarios.h"
#include "geometry/world.h"
#include "learner/checkpoint.h"
#include "learner/cpu_threads.h"
#include "learner/exported_actor.h"
#include "learner/maddpg_agent.h"
#include "learner/mappo_agent.h"
#include "learner/sac_agent.h"
#include "learner/train_presets.h"
#include "learner/trainer.h"
#include "sim/evaluation.h"
#include "sim/local_batched_env.h"
#include "sim/observation_codec.h"
#include "sim/residual_env.h"
#include "sim/scripted_policy.h"

namespace auvhunt::learner {
namespace {

constexpr int kEvalEpisodes = 50;
constexpr int kMaddpgEpisodes = 400;
constexpr int64_t kMappoEnvSteps = 16 * 64 * 600;  // 600 rollouts of 16 envs x 64 steps

sim::BatchConfig Batch(uint64_t seed, int envs) {
  sim::BatchConfig c;
  c.num_envs = envs;
  c.seed = seed;
  c.episode.jitter = true;
  c.episode.relative_bearing = true;
  c.episode.reward = sim::RewardPreset::kShaped;
  return c;
}

TrainConfig Training(const std::string& dir) {
  TrainConfig t;
  t.out_dir = dir;
  t.scenario = "learn-chase";
  t.episodes = 400;  // about 44 000 transitions and as many updates
  t.warmup_steps = 2000;
  t.updates_per_step = 1.0;
  t.replay_capacity = 100000;
  t.eval_every = 0;
  t.checkpoint_every = 0;
  t.progress = false;
  t.seed = 1;
  t.sac.hidden = 64;
  t.sac.batch_size = 256;
  t.episode = Batch(0, 1).episode;
  return t;
}

// `inner` with its actions residuals on scripted-fit.
std::unique_ptr<sim::ResidualEnv> OnScriptedFit(sim::BatchedEnv* inner,
                                                const geometry::CaptureSpec& capture) {
  sim::ResidualConfig rc;
  rc.base = std::make_shared<sim::ScriptedPolicy>(inner->spec(),
                                                  *sim::ScriptedVariant("scripted-fit", capture));
  rc.base_name = "scripted-fit";
  return *sim::ResidualEnv::Create(inner, rc);
}

// Frozen success (deterministic actions, jittered starts, seeds 1 000 000 + e).
double FrozenSuccess(std::shared_ptr<const geometry::World> world, sim::Policy* policy) {
  auto env = *sim::LocalBatchedEnv::Create(world, Batch(1000000, 10));
  auto results = sim::RunEpisodes(env.get(), policy, kEvalEpisodes);
  EXPECT_TRUE(results.ok()) << results.status();
  return sim::Summarize(*results).success.rate;
}

TEST(LearningTest, TwoHuntersLearnToCatchAFleeingEvader) {
  ApplyThreadPolicy(ThreadPolicy{});  // as `auvhunt train`: one torch thread, deterministic
  // scenarios/learn-chase.json: an empty 200 m box; the evader flees north
  // at 1 kn from between two hunters that start 30 m to its sides, heading
  // north as well. Capture: both hunters within 20 m (no bearing-gap rule).
  auto layout = geometry::LoadScenario("learn-chase");
  ASSERT_TRUE(layout.ok()) << layout.status();
  std::shared_ptr<const geometry::World> world = *geometry::World::Build(*layout);
  const std::string dir = ::testing::TempDir() + "/learning_run";
  std::filesystem::remove_all(dir);
  const TrainConfig config = Training(dir);

  // The same networks before any update (the trainer seeds them alike).
  auto probe = *sim::LocalBatchedEnv::Create(world, Batch(0, 1));
  struct Untrained : sim::Policy {
    SacAgent agent;
    Untrained(int h, int d, const SacConfig& c, uint64_t seed) : agent(h, d, c, seed) {}
    void Act(const sim::BatchStep& s, std::vector<float>* a) override {
      agent.Act(s.observation, static_cast<int>(s.episode.size()), true, a);
    }
  } untrained(probe->spec().num_hunters, probe->spec().observation_size(), config.sac, config.seed);
  const double before = FrozenSuccess(world, &untrained);

  auto env = *sim::LocalBatchedEnv::Create(world, Batch(1000003, 4));  // as `train --seed 1`
  auto result = Train(env.get(), nullptr, config);
  ASSERT_TRUE(result.ok()) << result.status();
  auto actor = ExportedActor::Load(*LatestCheckpoint(dir));
  ASSERT_TRUE(actor.ok()) << actor.status();
  LearnedPolicy trained(*actor);
  const double after = FrozenSuccess(world, &trained);

  std::printf(
      "frozen success over %d episodes: untrained %.0f %%, trained %.0f %% (%lld "
      "transitions, %lld updates)\n",
      kEvalEpisodes, 100 * before, 100 * after, static_cast<long long>(result->env_steps),
      static_cast<long long>(result->updates));
  EXPECT_LE(before, 0.10);
  EXPECT_GE(after, 0.50) << "after " << result->env_steps << " transitions, " << result->updates
                         << " updates";
}

// MADDPG learns the same pursuit: trained for a fixed number of episodes
// (deterministic actors, joint critics, exploration noise falling over the
// run), its frozen team catches the evader its untrained networks never
// catch.
TEST(LearningTest, MaddpgHuntersLearnToCatchAFleeingEvader) {
  ApplyThreadPolicy(ThreadPolicy{});
  auto layout = geometry::LoadScenario("learn-chase");
  ASSERT_TRUE(layout.ok()) << layout.status();
  std::shared_ptr<const geometry::World> world = *geometry::World::Build(*layout);
  const std::string dir = ::testing::TempDir() + "/maddpg_learning_run";
  std::filesystem::remove_all(dir);
  TrainConfig config = Training(dir);
  config.algorithm = Algorithm::kMaddpg;
  config.episodes = kMaddpgEpisodes;
  config.sac.critic = CriticInput::kJoint;
  config.maddpg.noise_decay_transitions = 30000;

  auto probe = *sim::LocalBatchedEnv::Create(world, Batch(0, 1));
  struct Untrained : sim::Policy {
    MaddpgAgent agent;
    Untrained(int h, int d, const TrainConfig& c) : agent(h, d, c.sac, c.maddpg, c.seed) {}
    void Act(const sim::BatchStep& s, std::vector<float>* a) override {
      agent.Act(s.observation, static_cast<int>(s.episode.size()), true, a);
    }
  } untrained(probe->spec().num_hunters, probe->spec().observation_size(), config);
  const double before = FrozenSuccess(world, &untrained);

  auto env = *sim::LocalBatchedEnv::Create(world, Batch(1000003, 4));
  auto result = Train(env.get(), nullptr, config);
  ASSERT_TRUE(result.ok()) << result.status();
  auto actor = ExportedActor::Load(*LatestCheckpoint(dir));
  ASSERT_TRUE(actor.ok()) << actor.status();
  EXPECT_EQ(actor->info().algorithm, "maddpg");
  LearnedPolicy trained(*actor);
  const double after = FrozenSuccess(world, &trained);
  std::printf(
      "maddpg: frozen success over %d episodes: untrained %.0f %%, trained %.0f %% (%lld "
      "transitions, %lld updates)\n",
      kEvalEpisodes, 100 * before, 100 * after, static_cast<long long>(result->env_steps),
      static_cast<long long>(result->updates));
  EXPECT_LE(before, 0.10);
  EXPECT_GE(after, 0.50) << "after " << result->env_steps << " transitions";
}

// Residual hunters (docs/model.md#learning-from-the-scripted-hunters) on the
// scripted hunters sized to the 20 m capture radius (`scripted-fit`; the
// default ring sits 35 m out and never captures here): after a short training
// they still capture with their base, where the from-scratch twin of the same
// length has not learned to. (Cloning the stateful scripted hunters into a
// memoryless actor does not capture here: RESULTS.md, M0.)
TEST(LearningTest, ResidualHuntersKeepTheirBaseWhereTheirFromScratchTwinFails) {
  ApplyThreadPolicy(ThreadPolicy{});
  auto layout = geometry::LoadScenario("learn-chase");
  ASSERT_TRUE(layout.ok()) << layout.status();
  std::shared_ptr<const geometry::World> world = *geometry::World::Build(*layout);
  auto wrap = [&](sim::BatchedEnv* inner) { return OnScriptedFit(inner, layout->capture); };
  auto run = [&](bool residual, const std::string& name) {
    const std::string dir = ::testing::TempDir() + "/" + name;
    std::filesystem::remove_all(dir);
    TrainConfig config = Training(dir);
    config.episodes = 40;
    auto world_env = *sim::LocalBatchedEnv::Create(world, Batch(1000003, 4));
    std::unique_ptr<sim::ResidualEnv> wrapped;
    sim::BatchedEnv* env = world_env.get();
    if (residual) {
      config.residual_base = "scripted-fit";
      config.sac.zero_actor_head = true;
      wrapped = wrap(env);
      env = wrapped.get();
    }
    auto result = Train(env, nullptr, config);
    EXPECT_TRUE(result.ok()) << result.status();
    auto actor = ExportedActor::Load(*LatestCheckpoint(dir));
    EXPECT_TRUE(actor.ok()) << actor.status();
    EXPECT_EQ(actor->info().residual_base, residual ? "scripted-fit" : "");
    LearnedPolicy policy(*actor);
    auto eval_world = *sim::LocalBatchedEnv::Create(world, Batch(1000000, 10));
    std::unique_ptr<sim::ResidualEnv> eval_wrapped;
    sim::BatchedEnv* eval = eval_world.get();
    if (residual) {
      eval_wrapped = wrap(eval);
      eval = eval_wrapped.get();
    }
    auto results = sim::RunEpisodes(eval, &policy, kEvalEpisodes);
    EXPECT_TRUE(results.ok()) << results.status();
    return sim::Summarize(*results).success.rate;
  };
  const double scratch = run(false, "scratch_run");
  const double residual = run(true, "residual_run");
  std::printf(
      "frozen success after 40 episodes over %d episodes: from scratch %.0f %%, "
      "residual on scripted-fit %.0f %%\n",
      kEvalEpisodes, 100 * scratch, 100 * residual);
  EXPECT_GT(residual, scratch);
  EXPECT_GE(residual, 0.8);
}

// The run keeps the actors of its best milestone evaluation in best/, an
// actors folder whose milestone success is the best row of eval.csv.
TEST(LearningTest, TheBestMilestonesActorsAreKept) {
  ApplyThreadPolicy(ThreadPolicy{});
  auto layout = geometry::LoadScenario("learn-chase");
  ASSERT_TRUE(layout.ok()) << layout.status();
  std::shared_ptr<const geometry::World> world = *geometry::World::Build(*layout);
  auto wrap = [&](sim::BatchedEnv* inner) { return OnScriptedFit(inner, layout->capture); };
  const std::string dir = ::testing::TempDir() + "/best_run";
  std::filesystem::remove_all(dir);
  TrainConfig config = Training(dir);
  config.episodes = 24;
  config.eval_every = 8;
  config.eval_episodes = 10;
  config.residual_base = "scripted-fit";
  config.sac.zero_actor_head = true;
  auto world_env = *sim::LocalBatchedEnv::Create(world, Batch(1000003, 4));
  auto eval_world = *sim::LocalBatchedEnv::Create(world, Batch(1000000, 5));
  auto env = wrap(world_env.get());
  auto eval = wrap(eval_world.get());
  auto result = Train(env.get(), eval.get(), config);
  ASSERT_TRUE(result.ok()) << result.status();

  std::ifstream csv(dir + "/eval.csv");
  std::string line;
  std::getline(csv, line);  // header
  double best = 0.0;
  int rows = 0;
  while (std::getline(csv, line)) {
    std::istringstream fields(line);
    std::string episode, success;
    std::getline(fields, episode, ',');
    std::getline(fields, success, ',');
    best = std::max(best, std::stod(success));
    ++rows;
  }
  ASSERT_EQ(rows, 3);
  ASSERT_GT(best, 0.0) << "the residual on scripted-fit captures from the start";
  EXPECT_NEAR(BestMilestoneSuccess(dir), best, 1e-4);
  auto actor = ExportedActor::Load(dir + "/best");
  ASSERT_TRUE(actor.ok()) << actor.status();
  EXPECT_EQ(actor->info().residual_base, "scripted-fit");
}

// MAPPO learns the same pursuit from scratch: a fixed number of rollouts
// (so of env-steps and updates, whatever the machine's speed); its frozen
// team catches the evader its untrained actor never catches.
TEST(LearningTest, MappoHuntersLearnToCatchAFleeingEvader) {
  ApplyThreadPolicy(ThreadPolicy{});
  auto layout = geometry::LoadScenario("learn-chase");
  ASSERT_TRUE(layout.ok()) << layout.status();
  std::shared_ptr<const geometry::World> world = *geometry::World::Build(*layout);
  const std::string dir = ::testing::TempDir() + "/learning_mappo";
  std::filesystem::remove_all(dir);
  TrainConfig config = Training(dir);
  config.algorithm = Algorithm::kMappo;
  config.capture = layout->capture;
  config.mappo.hidden = 64;
  config.mappo.rollout_steps = 64;
  config.mappo.env_steps = kMappoEnvSteps;
  config.mappo.eval_every_steps = 0;
  config.mappo.checkpoint_every_steps = 0;
  config.episode.reward = sim::RewardPreset::kTeam;
  config.episode.team_potential = true;
  sim::BatchConfig batch = Batch(TrainingEpisodeSeed(1), 16);
  batch.episode = config.episode;

  auto probe = *sim::LocalBatchedEnv::Create(world, batch);
  sim::ObservationCodec codec(probe->spec());
  struct Untrained : sim::Policy {
    MappoAgent agent;
    Untrained(int h, int d, int v, const MappoConfig& c, uint64_t seed) : agent(h, d, v, c, seed) {}
    void Act(const sim::BatchStep& s, std::vector<float>* a) override {
      agent.Act(s.observation, static_cast<int>(s.episode.size()), true, a);
    }
  } untrained(probe->spec().num_hunters, probe->spec().observation_size(),
              codec.central_state_size() + probe->spec().observation_size() + kLevelFeatures,
              config.mappo, config.seed);
  const double before = FrozenSuccess(world, &untrained);

  auto env = *sim::LocalBatchedEnv::Create(world, batch);
  auto result = TrainOnPolicy(env.get(), nullptr, config);
  ASSERT_TRUE(result.ok()) << result.status();
  auto actor = ExportedActor::Load(*LatestCheckpoint(dir));
  ASSERT_TRUE(actor.ok()) << actor.status();
  LearnedPolicy trained(*actor);
  const double after = FrozenSuccess(world, &trained);
  std::printf(
      "mappo: frozen success over %d episodes: untrained %.0f %%, trained %.0f %% (%lld "
      "env-steps, %lld updates)\n",
      kEvalEpisodes, 100 * before, 100 * after, static_cast<long long>(result->env_steps),
      static_cast<long long>(result->updates));
  EXPECT_LE(before, 0.10);
  EXPECT_GE(after, 0.50) << "after " << result->env_steps << " env-steps";
}

}  // namespace
}  // namespace auvhunt::learner

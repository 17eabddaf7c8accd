// The trainer: metrics, atomic checkpoints, resume, incompatible checkpoints.
#include "learner/trainer.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <vector>

#include "geometry/scenarios.h"
#include "learner/checkpoint.h"
#include "learner/curriculum.h"
#include "learner/exported_actor.h"
#include "learner/group_predictor.h"
#include "learner/group_predictor_factory.h"
#include "learner/predicting_env.h"
#include "learner/train_presets.h"
#include "sim/evaluation.h"
#include "sim/local_batched_env.h"

namespace auvhunt::learner {
namespace {

namespace fs = std::filesystem;

int CountLines(const fs::path& path) {
  std::ifstream in(path);
  std::string line;
  int n = 0;
  while (std::getline(in, line)) ++n;
  return n;
}

struct TrainSetup {
  std::shared_ptr<const geometry::World> world =
      *geometry::World::Build(*geometry::LoadScenario("training"));
  sim::BatchConfig batch() const {
    sim::BatchConfig c;
    c.num_envs = 2;
    c.episode.max_steps = 20;
    c.episode.jitter = true;
    return c;
  }
  TrainConfig train(const std::string& dir, int episodes) const {
    TrainConfig t;
    t.out_dir = dir;
    t.episodes = episodes;
    t.warmup_steps = 20;
    t.updates_per_step = 0.5;
    t.replay_capacity = 1000;
    t.checkpoint_every = 3;
    t.eval_every = 0;
    t.progress = false;
    t.sac.hidden = 16;
    t.sac.batch_size = 16;
    t.scenario = "training";
    t.episode = batch().episode;
    return t;
  }
};

// Training episodes are seeded in a range of their own: never a frozen,
// milestone or demo episode (1 000 000 + e and 2 000 000 + e, e < 10^6), nor
// another training seed's, for the first 10^9 episodes of every seed.
TEST(TrainerTest, TrainingSeedsAreDisjointFromEvaluationAndDemos) {
  constexpr uint64_t kEpisodes = 1000000000ULL;
  for (uint64_t seed = 0; seed < 1000; ++seed) {
    const uint64_t first = TrainingEpisodeSeed(seed), last = first + kEpisodes - 1;
    EXPECT_GT(first, sim::kFrozenSeed + 2 * 1000000) << seed;  // frozen and demo seeds below
    EXPECT_LT(last, TrainingEpisodeSeed(seed + 1)) << seed;    // the next seed's range above
  }
}

// Pruning removes only this run's older checkpoints: a second run started
// into the same folder (the library does not refuse it; the commands do)
// never deletes what its `latest` names, nor the first run's.
TEST(TrainerTest, PruningKeepsOtherRunsCheckpoints) {
  TrainSetup s;
  const std::string dir = ::testing::TempDir() + "/train_prune";
  fs::remove_all(dir);
  auto env = *sim::LocalBatchedEnv::Create(s.world, s.batch());
  TrainConfig first = s.train(dir, 6);
  first.checkpoint_every = 2;
  ASSERT_TRUE(Train(env.get(), nullptr, first).ok());
  EXPECT_TRUE(fs::exists(fs::path(dir) / "checkpoints" / "ckpt-000004"));
  EXPECT_TRUE(fs::exists(fs::path(dir) / "checkpoints" / "ckpt-000006"));
  EXPECT_FALSE(fs::exists(fs::path(dir) / "checkpoints" / "ckpt-000002"));
  TrainConfig second = s.train(dir, 2);
  ASSERT_TRUE(Train(env.get(), nullptr, second).ok());
  auto latest = LatestCheckpoint(dir);
  ASSERT_TRUE(latest.ok()) << latest.status();
  EXPECT_EQ(fs::path(*latest).filename(), "ckpt-000002");
  EXPECT_TRUE(fs::exists(fs::path(dir) / "checkpoints" / "ckpt-000006"));
  auto a = ReadCounters((fs::path(dir) / "checkpoints" / "ckpt-000006").string());
  auto b = ReadCounters(*latest);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->run_id.size(), 16u);
  EXPECT_NE(a->run_id, b->run_id);
}

TEST(TrainerTest, WritesMetricsAndCheckpointsAndResumes) {
  TrainSetup s;
  const std::string dir = ::testing::TempDir() + "/train_run";
  fs::remove_all(dir);
  auto env = *sim::LocalBatchedEnv::Create(s.world, s.batch());
  auto first = Train(env.get(), nullptr, s.train(dir, 6));
  ASSERT_TRUE(first.ok()) << first.status();
  EXPECT_EQ(first->episodes, 6);
  EXPECT_GT(first->updates, 0);
  EXPECT_EQ(CountLines(fs::path(dir) / "metrics.csv"), 1 + 6);
  auto latest = LatestCheckpoint(dir);
  ASSERT_TRUE(latest.ok()) << latest.status();
  EXPECT_TRUE(fs::exists(fs::path(*latest) / "replay.bin"));
  EXPECT_TRUE(ExportedActor::Load(*latest).ok());
  // No half-written checkpoint folders stay behind.
  for (const auto& e : fs::directory_iterator(fs::path(dir) / "checkpoints")) {
    EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << e.path();
  }

  // Resume to 10 episodes: the counters continue, metrics are appended.
  auto next_episode = CheckpointNextEpisode(dir);
  ASSERT_TRUE(next_episode.ok());
  sim::BatchConfig resumed = s.batch();
  resumed.seed += *next_episode;
  auto env2 = *sim::LocalBatchedEnv::Create(s.world, resumed);
  TrainConfig again = s.train(dir, 10);
  again.resume = true;
  auto second = Train(env2.get(), nullptr, again);
  ASSERT_TRUE(second.ok()) << second.status();
  EXPECT_EQ(second->episodes, 10);
  EXPECT_GT(second->updates, first->updates);
  EXPECT_EQ(CountLines(fs::path(dir) / "metrics.csv"), 1 + 10);

  // A checkpoint from another setup is refused, naming the difference.
  TrainConfig other = s.train(dir, 12);
  other.resume = true;
  other.sac.hidden = 32;
  auto refused = Train(env2.get(), nullptr, other);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.status().message().find("hidden"), std::string::npos) << refused.status();
  TrainConfig as_maddpg = s.train(dir, 12);
  as_maddpg.resume = true;
  as_maddpg.algorithm = Algorithm::kMaddpg;
  auto other_learner = Train(env2.get(), nullptr, as_maddpg);
  ASSERT_FALSE(other_learner.ok());
  EXPECT_NE(other_learner.status().message().find("learner is \"sac\" there but \"maddpg\""),
            std::string::npos)
      << other_learner.status();

  // ... and so is one from another environment, naming the spec's field.
  sim::BatchConfig lossy = resumed;
  lossy.episode.delay.loss_probability = 0.2;
  auto env3 = *sim::LocalBatchedEnv::Create(s.world, lossy);
  auto other_env = Train(env3.get(), nullptr, again);
  ASSERT_FALSE(other_env.ok());
  EXPECT_NE(
      other_env.status().message().find("episode.delay.loss_probability is 0.0 there but 0.2"),
      std::string::npos)
      << other_env.status();
  // The checkpoint records the spec, and its actors the same one.
  auto spec = ReadCheckpointSpec(*LatestCheckpoint(dir));
  ASSERT_TRUE(spec.ok()) << spec.status();
  EXPECT_EQ(spec->episode.max_steps, 20);
  auto actors = ExportedActor::Load(*LatestCheckpoint(dir));
  ASSERT_TRUE(actors.ok());
  EXPECT_EQ(actors->info().format, kActorsFormatV3);
  ASSERT_TRUE(actors->info().spec.has_value());
  EXPECT_EQ(actors->info().spec->observation_size(), spec->observation_size());
}

// The off-policy learners take the curriculum too: with a first level any
// team meets at once (a 10 km radius, no gap rule), the run is promoted to
// the scenario's own rule within a few episodes; those captures are written
// "level_capture" and are no full-task successes; the level round-trips
// through a checkpoint, and resuming without the ladder is refused.
TEST(TrainerTest, OffPolicyCurriculumPromotesAndResumesAtItsLevel) {
  TrainSetup s;
  const std::string dir = ::testing::TempDir() + "/train_curriculum";
  fs::remove_all(dir);
  CurriculumConfig ladder;
  ladder.name = "test";
  sim::Difficulty easy;
  easy.capture_radius_m = 10000.0;
  easy.gap_rule = false;
  ladder.levels = {easy, sim::Difficulty{}};
  ladder.window = 2;
  ladder.promote_at = 1.0;
  ladder.replay = 0.0;
  auto env = *sim::LocalBatchedEnv::Create(s.world, s.batch());
  TrainConfig t = s.train(dir, 6);
  t.curriculum = std::make_shared<const CurriculumConfig>(ladder);
  auto first = Train(env.get(), nullptr, t);
  ASSERT_TRUE(first.ok()) << first.status();
  std::ifstream metrics(fs::path(dir) / "metrics.csv");
  std::string header, row;
  std::getline(metrics, header);
  EXPECT_EQ(header.substr(header.rfind(',') + 1), "level");
  std::vector<std::string> rows;
  while (std::getline(metrics, row)) rows.push_back(row);
  ASSERT_EQ(rows.size(), 6u);
  // The two episodes started at level 0 capture at once, at that level.
  for (int i = 0; i < 2; ++i) {
    EXPECT_NE(rows[i].find(",level_capture,"), std::string::npos) << rows[i];
    EXPECT_EQ(rows[i].substr(rows[i].rfind(',') + 1), "0");
  }
  EXPECT_EQ(rows.back().substr(rows.back().rfind(',') + 1), "1");
  EXPECT_EQ(first->success.successes, 0);  // no capture under the scenario's rule
  auto counters = ReadCounters(*LatestCheckpoint(dir));
  ASSERT_TRUE(counters.ok());
  EXPECT_NE(counters->curriculum.find("\"level\":1"), std::string::npos) << counters->curriculum;

  TrainConfig again = s.train(dir, 8);
  again.resume = true;
  auto refused = Train(env.get(), nullptr, again);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.status().message().find("--curriculum"), std::string::npos);
  again.curriculum = t.curriculum;
  auto env2 = *sim::LocalBatchedEnv::Create(s.world, s.batch());
  auto second = Train(env2.get(), nullptr, again);
  ASSERT_TRUE(second.ok()) << second.status();
  EXPECT_EQ(second->episodes, 8);
  std::ifstream resumed(fs::path(dir) / "metrics.csv");
  std::string last;
  while (std::getline(resumed, row)) last = row;
  EXPECT_EQ(last.substr(last.rfind(',') + 1), "1");  // resumed at level 1, not 0
}

// With one env, a checkpoint falls between episodes, so an interrupted and
// resumed run must reproduce the uninterrupted one bit for bit: the same
// episodes, losses and final actor weights.
// Both learners (SAC, MADDPG): a run stopped and resumed writes the same
// metrics and the same actors as one that never stopped.
class TrainerResumeTest : public ::testing::TestWithParam<std::string> {};

TEST_P(TrainerResumeTest, ResumeContinuesExactlyAsAnUninterruptedRun) {
  TrainSetup s;
  const std::string algorithm = GetParam();
  auto train = [&](const std::string& dir, int episodes) {
    TrainConfig t = s.train(dir, episodes);
    t.algorithm = *ParseAlgorithm(algorithm);
    if (algorithm == "maddpg") t.sac.critic = CriticInput::kJoint;
    return t;
  };
  sim::BatchConfig one = s.batch();
  one.num_envs = 1;
  auto read = [](const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  // Drops the wall-clock column, the only one allowed to differ.
  auto without_wall = [&](const fs::path& path) {
    std::istringstream in(read(path));
    std::string line, out;
    while (std::getline(in, line)) out += line.substr(0, line.rfind(',')) + "\n";
    return out;
  };

  const std::string straight = ::testing::TempDir() + "/train_straight_" + algorithm;
  fs::remove_all(straight);
  auto env = *sim::LocalBatchedEnv::Create(s.world, one);
  ASSERT_TRUE(Train(env.get(), nullptr, train(straight, 8)).ok());

  const std::string split = ::testing::TempDir() + "/train_split_" + algorithm;
  fs::remove_all(split);
  auto env_a = *sim::LocalBatchedEnv::Create(s.world, one);
  ASSERT_TRUE(Train(env_a.get(), nullptr, train(split, 3)).ok());
  sim::BatchConfig resumed = one;
  resumed.seed += *CheckpointNextEpisode(split);
  auto env_b = *sim::LocalBatchedEnv::Create(s.world, resumed);
  TrainConfig again = train(split, 8);
  again.resume = true;
  auto second = Train(env_b.get(), nullptr, again);
  ASSERT_TRUE(second.ok()) << second.status();

  EXPECT_EQ(without_wall(fs::path(split) / "metrics.csv"),
            without_wall(fs::path(straight) / "metrics.csv"));
  const std::string actors_straight = read(fs::path(*LatestCheckpoint(straight)) / "actors.bin");
  EXPECT_FALSE(actors_straight.empty());
  EXPECT_EQ(read(fs::path(*LatestCheckpoint(split)) / "actors.bin"), actors_straight);
}

INSTANTIATE_TEST_SUITE_P(Learners, TrainerResumeTest, ::testing::Values("sac", "maddpg"));

// A learned predictor's networks and training pairs travel with the
// checkpoint and come back on resume.
TEST(TrainerTest, CheckpointsCarryTheLearnedPredictor) {
  TrainSetup s;
  const std::string dir = ::testing::TempDir() + "/train_mlp";
  fs::remove_all(dir);
  auto make_model = [] {
    GroupPredictorConfig c;
    c.kind = "mlp";
    c.hidden = 16;
    c.batch_size = 16;
    c.capacity = 5000;
    return std::shared_ptr<GroupPredictor>(*MakeGroupPredictor(c));
  };
  // Trains (or, with `resume`, only reloads: the run already has its 4
  // episodes) through an mlp slot with a fresh model, and returns the model.
  auto run = [&](bool resume) {
    const sim::BatchConfig batch = s.batch();
    auto env = *sim::LocalBatchedEnv::Create(s.world, batch);
    GroupPredictorUse use;
    use.model = make_model();
    auto slot = *PredictingEnv::Create(env.get(), "mlp", use);
    TrainConfig config = s.train(dir, 4);
    config.predictor = "mlp";
    config.group_predictor = use.model;
    config.resume = resume;
    EXPECT_TRUE(Train(slot.get(), nullptr, config).ok());
    return use.model;
  };
  const auto trained = run(false);
  const int64_t pairs = trained->num_pairs(), steps = trained->num_train_steps();
  EXPECT_GT(pairs, 0);
  EXPECT_GT(steps, 0);
  EXPECT_TRUE(fs::exists(fs::path(*LatestCheckpoint(dir)) / "mlp_pairs.bin"));

  // Resume with a fresh model: it comes back as saved.
  const auto resumed = run(true);
  EXPECT_EQ(resumed->num_pairs(), pairs);
  EXPECT_EQ(resumed->num_train_steps(), steps);
}

TEST(TrainerTest, RejectsBadConfig) {
  TrainSetup s;
  auto env = *sim::LocalBatchedEnv::Create(s.world, s.batch());
  TrainConfig bad = s.train("", 5);
  auto result = Train(env.get(), nullptr, bad);
  ASSERT_FALSE(result.ok());
  EXPECT_NE(result.status().message().find("out"), std::string::npos);
}

}  // namespace
}  // namespace auvhunt::learner

// Demonstrations: the file round-trips and refuses what it cannot be
// (another spec, a truncated or corrupt file), episodes differ, rendering
// goes through the predictor slot, minibatches hold the demo share, and the
// cloning and Q-filter terms are finite.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "geometry/scenarios.h"
#include "geometry/world.h"
#include "learner/demo_file.h"
#include "learner/demo_render.h"
#include "learner/minibatch.h"
#include "learner/sac_agent.h"
#include "sim/local_batched_env.h"
#include "sim/scripted_policy.h"

namespace auvhunt::learner {
namespace {

namespace fs = std::filesystem;

// Five scripted episodes of at most 15 steps on `training`, as `auvhunt
// demos` records them (seeds 2 000 000 + e, start jitter on).
DemoSet Record(int latency = 2) {
  auto world = *geometry::World::Build(*geometry::LoadScenario("training"));
  sim::BatchConfig batch;
  batch.num_envs = 2;
  batch.seed = kDemoSeed;
  batch.episode.jitter = true;
  batch.episode.max_steps = 15;
  batch.episode.delay.latency = latency;
  batch.episode.reward = sim::RewardPreset::kTeam;
  auto env = *sim::LocalBatchedEnv::Create(world, batch);
  sim::ScriptedPolicy scripted(env->spec());
  DemoSet demos;
  demos.header.spec = env->spec();
  demos.header.policy = "scripted";
  demos.header.scenario = "training";
  auto episodes = RecordDemos(env.get(), &scripted, 5);
  EXPECT_TRUE(episodes.ok()) << episodes.status();
  demos.episodes = std::move(*episodes);
  return demos;
}

std::string Path(const std::string& name) { return ::testing::TempDir() + "/" + name; }

TEST(DemoFileTest, RoundTripsEpisodeByEpisode) {
  const DemoSet demos = Record();
  ASSERT_EQ(demos.episodes.size(), 5u);
  for (size_t e = 0; e < demos.episodes.size(); ++e) {
    EXPECT_EQ(demos.episodes[e].number, static_cast<int64_t>(e));
    EXPECT_EQ(demos.episodes[e].steps(6), 15);  // the scripted hunters take longer to capture
    EXPECT_TRUE(demos.episodes[e].truncated);
  }
  for (float a : demos.episodes[0].action) EXPECT_LE(std::abs(a), kDemoActionLimit);
  const std::string path = Path("round_trip.demos");
  ASSERT_TRUE(WriteDemos(path, demos).ok());
  auto read = ReadDemos(path);
  ASSERT_TRUE(read.ok()) << read.status();
  EXPECT_EQ(read->rows(), demos.rows());
  EXPECT_EQ(read->header.policy, "scripted");
  EXPECT_TRUE(CheckDemosMatch(*read, demos.header.spec).ok());
  ASSERT_EQ(read->episodes.size(), demos.episodes.size());
  for (size_t e = 0; e < demos.episodes.size(); ++e) {
    const DemoEpisode &a = demos.episodes[e], &b = read->episodes[e];
    EXPECT_EQ(a.observation, b.observation);
    EXPECT_EQ(a.global_state, b.global_state);
    EXPECT_EQ(a.information_age, b.information_age);
    EXPECT_EQ(a.action, b.action);
    EXPECT_EQ(a.reward, b.reward);
    EXPECT_EQ(a.outcome, b.outcome);
  }
}

TEST(DemoFileTest, TwoEpisodesDiffer) {
  const DemoSet demos = Record();
  // Start jitter: the first observations (and so the episodes) differ.
  const int d = demos.header.spec.observation_size();
  const auto& a = demos.episodes[0].observation;
  const auto& b = demos.episodes[1].observation;
  EXPECT_NE(std::vector<float>(a.begin(), a.begin() + 6 * d),
            std::vector<float>(b.begin(), b.begin() + 6 * d));
  EXPECT_NE(demos.episodes[0].action, demos.episodes[1].action);
}

TEST(DemoFileTest, AnotherSpecIsRefusedNamingTheField) {
  const DemoSet demos = Record(/*latency=*/0);
  const DemoSet other = Record(/*latency=*/2);
  const absl::Status s = CheckDemosMatch(demos, other.header.spec);
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("episode.delay.latency is 0 there but 2 here"), std::string::npos)
      << s;
}

TEST(DemoFileTest, MissingCorruptAndTruncatedFilesAreClearErrors) {
  EXPECT_EQ(ReadDemos(Path("no_such.demos")).status().code(), absl::StatusCode::kNotFound);
  const std::string path = Path("bad.demos");
  { std::ofstream(path) << "hello\n"; }
  EXPECT_NE(ReadDemos(path).status().message().find("not a demo file"), std::string::npos);
  { std::ofstream(path) << kDemosFormat << "\n{\"policy\": 3\n"; }
  EXPECT_NE(ReadDemos(path).status().message().find("corrupt header"), std::string::npos);

  ASSERT_TRUE(WriteDemos(path, Record()).ok());
  const auto size = fs::file_size(path);
  fs::resize_file(path, size - 100);
  const absl::Status truncated = ReadDemos(path).status();
  EXPECT_EQ(truncated.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(truncated.message().find("truncated"), std::string::npos) << truncated;

  // An episode that declares far more steps than the file holds is refused
  // before anything is allocated for it: the header line, then one episode
  // of 10^6 steps in 40 bytes.
  ASSERT_TRUE(WriteDemos(path, Record()).ok());
  std::string head;
  {
    std::ifstream in(path, std::ios::binary);
    std::string line;
    std::getline(in, line);
    head = line + "\n";
    std::getline(in, line);
    head += line + "\n";
  }
  {
    std::ofstream out(path, std::ios::binary);
    out << head;
    const int64_t episode[5] = {0, 1000000, 1, 0, 1};
    out.write(reinterpret_cast<const char*>(episode), sizeof episode);
  }
  const absl::Status huge = ReadDemos(path).status();
  EXPECT_EQ(huge.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(huge.message().find("declares"), std::string::npos) << huge;
}

// Rows sampled alike from two buffers of the same rows.
TransitionBatch SampleAll(const ReplayBuffer& rows, uint64_t seed) {
  std::mt19937_64 rng(seed);
  TransitionBatch batch;
  rows.Sample(64, &rng, &batch);
  return batch;
}

TEST(DemoRenderTest, RowsGoThroughThePredictorSlot) {
  const DemoSet demos = Record();
  auto hold = RenderDemos(demos, "hold", nullptr);
  auto oracle = RenderDemos(demos, "oracle", nullptr);
  ASSERT_TRUE(hold.ok()) << hold.status();
  ASSERT_TRUE(oracle.ok()) << oracle.status();
  EXPECT_EQ(hold->rows->size(), demos.rows());
  EXPECT_EQ(oracle->rows->size(), demos.rows());
  EXPECT_EQ(oracle->view, "oracle");
  // The same rows: own states, actions and rewards agree; the oracle sees
  // its collaborators where they are, hold where they were 2 steps ago.
  const TransitionBatch a = SampleAll(*hold->rows, 3), b = SampleAll(*oracle->rows, 3);
  EXPECT_EQ(a.action, b.action);
  EXPECT_EQ(a.reward, b.reward);
  const int d = demos.header.spec.observation_size();
  int mates_differ = 0;
  for (size_t row = 0; row < a.obs.size() / d; ++row) {
    for (int k = 0; k < 7; ++k) EXPECT_EQ(a.obs[row * d + k], b.obs[row * d + k]);
    for (int k = 7; k < 22; ++k) mates_differ += a.obs[row * d + k] != b.obs[row * d + k];
  }
  EXPECT_GT(mates_differ, 0);
  // A learned predictor without a frozen model sees the hold view, and says so.
  auto ssig = RenderDemos(demos, "ssig", nullptr);
  ASSERT_TRUE(ssig.ok()) << ssig.status();
  EXPECT_EQ(ssig->view, "hold");
  EXPECT_EQ(SampleAll(*ssig->rows, 3).obs, a.obs);
}

TEST(MinibatchTest, HoldsTheDemoFractionAndTheCentralStates) {
  const DemoSet demos = Record();
  auto rendered = RenderDemos(demos, "hold", nullptr);
  ASSERT_TRUE(rendered.ok());
  DemoConfig config;
  config.rows = std::move(rendered->rows);
  config.fraction = 0.25;
  const sim::EnvSpec& spec = demos.header.spec;
  MinibatchSampler sampler(spec, /*central=*/true, config);
  ReplayBuffer online(1000, spec.num_hunters, spec.observation_size(), spec.global_state_size());
  EXPECT_FALSE(sampler.Ready(online, 64));  // no online rows yet
  // Online rows: the demos' own transitions again, under another name.
  std::mt19937_64 rng(1);
  TransitionBatch filler;
  config.rows->Sample(64, &rng, &filler);
  sim::BatchStep before, after;
  for (int b = 0; b < 64; ++b) {
    before.observation.assign(filler.obs.begin() + b * 6 * 40, filler.obs.begin() + (b + 1) * 240);
    before.global_state.assign(filler.global.begin() + b * 49,
                               filler.global.begin() + (b + 1) * 49);
    after.observation = before.observation;
    after.global_state = before.global_state;
    after.reward.assign(6, 0.0f);
    after.terminated = {0};
    after.truncated = {0};
    online.Add(before, std::vector<float>(18, 0.0f), after);
  }
  ASSERT_TRUE(sampler.Ready(online, 64));
  TransitionBatch batch;
  sampler.Sample(online, 64, &rng, &batch);
  EXPECT_EQ(batch.size, 64);
  ASSERT_EQ(batch.demo.size(), 64u);
  int from_demos = 0;
  for (float m : batch.demo) from_demos += m == 1.0f;
  EXPECT_EQ(from_demos, 16);
  const int c = sim::ObservationCodec(spec).central_state_size();
  EXPECT_EQ(c, 8 * 6 + 7);
  EXPECT_EQ(batch.central.size(), 64u * 6 * c);
  EXPECT_EQ(batch.next_central.size(), 64u * 6 * c);
  EXPECT_EQ(batch.obs.size(), 64u * 6 * 40);
}

TEST(CloningTest, TheLossIsFiniteOnSaturatedActionsAndFitsThem) {
  SacConfig config;
  config.hidden = 32;
  const int h = 2, d = 4, b = 64;
  SacAgent agent(h, d, config, 5);
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(-1, 1);
  TransitionBatch batch;
  batch.size = b;
  batch.obs.resize(b * h * d);
  for (auto& x : batch.obs) x = u(rng);
  batch.action.resize(b * h * 3);
  // Exactly ±1 (the sign of the first observation number): atanh(±1) is
  // infinite, so the loss must clip.
  for (int r = 0; r < b * h; ++r) {
    for (int k = 0; k < 3; ++k) batch.action[r * 3 + k] = batch.obs[r * d] > 0 ? 1.0f : -1.0f;
  }
  double loss = 0.0;
  for (int step = 0; step < 400; ++step) {
    loss = agent.PretrainActor(batch);
    ASSERT_TRUE(std::isfinite(loss)) << step;
  }
  std::vector<float> actions;
  agent.Act(batch.obs, b, true, &actions);
  int right = 0;
  for (int r = 0; r < b * h; ++r) right += (actions[r * 3] > 0) == (batch.obs[r * d] > 0);
  EXPECT_GE(right, b * h * 9 / 10);
}

TEST(CentralCriticTest, UpdatesWithLayerNormAndTheQFilterAreFinite) {
  SacConfig config;
  config.hidden = 32;
  config.batch_size = 32;
  config.critic = CriticInput::kCentral;
  config.critic_layer_norm = true;
  config.entropy_backup = false;
  const int h = 3, d = 5, c = 8 * h + 7, b = 32;
  SacAgent agent(h, d, config, 2, c);
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> u(-1, 1);
  TransitionBatch batch;
  batch.size = b;
  for (auto* v : {&batch.obs, &batch.next_obs}) v->resize(b * h * d);
  for (auto* v : {&batch.central, &batch.next_central}) v->resize(b * h * c);
  batch.action.resize(b * h * 3);
  batch.reward.resize(b * h);
  batch.done.assign(b, 0.0f);
  batch.demo.assign(b, 0.0f);
  for (int r = 0; r < b / 2; ++r) batch.demo[r] = 1.0f;
  for (auto* v : {&batch.obs, &batch.next_obs, &batch.central, &batch.next_central, &batch.action,
                  &batch.reward}) {
    for (auto& x : *v) x = u(rng);
  }
  UpdateOptions options;
  options.bc_weight = 1.0;
  for (int k = 0; k < 20; ++k) {
    const UpdateStats s = agent.Update(batch, options);
    ASSERT_TRUE(std::isfinite(s.critic_loss) && std::isfinite(s.actor_loss) &&
                std::isfinite(s.bc_loss))
        << k;
    EXPECT_GE(s.q_filter, 0.0);
    EXPECT_LE(s.q_filter, 1.0);
  }
  // Critic-only steps leave the actors as they are.
  std::vector<float> before, after;
  agent.Act(batch.obs, b, true, &before);
  UpdateOptions critic_only;
  critic_only.critic_only = true;
  agent.Update(batch, critic_only);
  agent.Act(batch.obs, b, true, &after);
  EXPECT_EQ(before, after);
}

// Residual actors start with a zero last layer: the deterministic residual
// is exactly 0, so the actions are the base's.
TEST(CloningTest, AZeroHeadActsWithExactlyZero) {
  SacConfig config;
  config.hidden = 16;
  config.zero_actor_head = true;
  SacAgent agent(3, 7, config, 4);
  std::vector<float> obs(5 * 3 * 7, 0.3f), actions;
  agent.Act(obs, 5, true, &actions);
  ASSERT_EQ(actions.size(), 5u * 3 * 3);
  for (float a : actions) EXPECT_EQ(a, 0.0f);
}

}  // namespace
}  // namespace auvhunt::learner

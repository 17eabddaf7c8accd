// Batches (docs/simulation.md#batches-auto-reset-and-seeds): determinism,
// batch = single runs, same-step auto-reset, seeds, bad actions, and
// robustness under random actions.
#include <gtest/gtest.h>
#include <malloc.h>

#include <cmath>

#include "geometry/scenarios.h"
#include "sim/evaluation.h"
#include "sim/local_batched_env.h"
#include "sim/policy.h"

namespace auvhunt::sim {
namespace {

std::shared_ptr<const geometry::World> Training() {
  static auto world = *geometry::World::Build(*geometry::LoadScenario("training"));
  return world;
}

std::unique_ptr<LocalBatchedEnv> MakeEnv(int n, uint64_t seed, int threads = 0, int keep = 0,
                                         int max_steps = 60) {
  BatchConfig config;
  config.num_envs = n;
  config.seed = seed;
  config.num_threads = threads;
  config.keep_trajectories = keep;
  config.episode.jitter = true;
  config.episode.max_steps = max_steps;
  auto env = LocalBatchedEnv::Create(Training(), config);
  EXPECT_TRUE(env.ok()) << env.status();
  return std::move(*env);
}

TEST(BatchTest, SameSeedGivesBitIdenticalTrajectories) {
  auto run = [](int threads) {
    auto env = MakeEnv(4, 42, threads, /*keep=*/100);
    RandomPolicy policy(env->spec(), 7);
    EXPECT_TRUE(RunEpisodes(env.get(), &policy, 8).ok());
    std::vector<RecordedEpisode> out(env->recorded().begin(), env->recorded().end());
    std::sort(out.begin(), out.end(),
              [](const auto& a, const auto& b) { return a.summary.episode < b.summary.episode; });
    return out;
  };
  const auto a = run(0), b = run(1);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].frames.size(), b[i].frames.size());
    for (size_t f = 0; f < a[i].frames.size(); ++f) {
      EXPECT_EQ(a[i].frames[f].evader, b[i].frames[f].evader);
      for (size_t h = 0; h < a[i].frames[f].hunters.size(); ++h) {
        EXPECT_EQ(a[i].frames[f].hunters[h].position, b[i].frames[f].hunters[h].position);
        EXPECT_EQ(a[i].frames[f].hunters[h].heading, b[i].frames[f].hunters[h].heading);
      }
    }
  }
}

// Actions that depend only on the observation, so that the same episode
// gets the same actions wherever it runs.
class ObservationDrivenPolicy : public Policy {
 public:
  explicit ObservationDrivenPolicy(const EnvSpec& spec) : spec_(spec) {}
  void Act(const BatchStep& step, std::vector<float>* actions) override {
    const int h = spec_.num_hunters, d = spec_.observation_size();
    const int n = static_cast<int>(step.episode.size());
    actions->assign(n * h * 3, 0.0f);
    for (int k = 0; k < n * h; ++k) {
      const float* o = step.observation.data() + k * d;
      (*actions)[k * 3 + 0] = std::sin(10 * o[0] + 3 * o[1]);
      (*actions)[k * 3 + 1] = std::cos(7 * o[2]);
      (*actions)[k * 3 + 2] = std::sin(5 * o[22] - 2 * o[3]);
    }
  }

 private:
  EnvSpec spec_;
};

TEST(BatchTest, ABatchOfNEqualsNSingleRuns) {
  const int n = 5;
  auto batch = MakeEnv(n, 100);
  ObservationDrivenPolicy policy(batch->spec());
  auto together = RunEpisodes(batch.get(), &policy, n);
  ASSERT_TRUE(together.ok());
  for (int k = 0; k < n; ++k) {
    auto single = MakeEnv(1, 100 + k);
    auto alone = RunEpisodes(single.get(), &policy, 1);
    ASSERT_TRUE(alone.ok());
    const EpisodeSummary& a = (*together)[k];
    const EpisodeSummary& b = (*alone)[0];
    EXPECT_EQ(a.seed, b.seed);
    EXPECT_EQ(a.outcome, b.outcome) << k;
    EXPECT_EQ(a.steps, b.steps) << k;
    EXPECT_EQ(a.mean_return, b.mean_return) << k;
  }
}

TEST(BatchTest, ASetOfLayoutsEqualsItsLayoutsRunOneByOne) {
  auto layouts = geometry::LoadLayoutSet("gen:3000000:3");
  ASSERT_TRUE(layouts.ok()) << layouts.status();
  std::vector<std::shared_ptr<const geometry::World>> worlds;
  for (const auto& layout : *layouts) worlds.push_back(*geometry::World::Build(layout));
  BatchConfig config;
  config.num_envs = 4;
  config.seed = 300;
  config.keep_trajectories = 20;
  config.layout_offset = 1;
  config.episode.jitter = true;
  config.episode.max_steps = 80;
  auto set = LocalBatchedEnv::Create(worlds, config);
  ASSERT_TRUE(set.ok()) << set.status();
  EXPECT_EQ((*set)->num_worlds(), 3);
  ObservationDrivenPolicy policy((*set)->spec());
  const int n = 7;
  auto together = RunEpisodes(set->get(), &policy, n);
  ASSERT_TRUE(together.ok()) << together.status();
  for (int e = 0; e < n; ++e) {
    const int layout = (e + 1) % 3;
    for (const auto& recorded : (*set)->recorded()) {
      if (recorded.summary.episode == e) {
        EXPECT_EQ(recorded.world, worlds[layout]) << e;
      }
    }
    BatchConfig one = config;
    one.num_envs = 1;
    one.seed = 300 + e;
    one.layout_offset = 0;
    auto single = LocalBatchedEnv::Create(worlds[layout], one);
    ASSERT_TRUE(single.ok());
    auto alone = RunEpisodes(single->get(), &policy, 1);
    ASSERT_TRUE(alone.ok());
    const EpisodeSummary& a = (*together)[e];
    const EpisodeSummary& b = (*alone)[0];
    EXPECT_EQ(a.seed, b.seed);
    EXPECT_EQ(a.outcome, b.outcome) << e;
    EXPECT_EQ(a.steps, b.steps) << e;
    EXPECT_EQ(a.mean_return, b.mean_return) << e;
  }
  // Layouts the batch cannot share are refused, naming the world.
  geometry::Layout five = (*layouts)[0];
  five.hunters.pop_back();
  auto mixed = LocalBatchedEnv::Create({worlds[0], *geometry::World::Build(five)}, config);
  EXPECT_EQ(mixed.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(mixed.status().message().find("worlds[1]"), std::string::npos) << mixed.status();
  config.layout_offset = -1;
  EXPECT_EQ(LocalBatchedEnv::Create(worlds, config).status().code(),
            absl::StatusCode::kInvalidArgument);
}

// The recording bound holds what recording really keeps: every kept frame
// with its hunters' states, sonar readings, information ages and reward
// terms, for episodes that run to the step limit.
TEST(BatchTest, RecordingStaysWithinItsBound) {
  EXPECT_EQ(MakeEnv(3, 1)->recording_bytes_bound(), 0u);
  auto env = MakeEnv(3, 1, 0, 4, 40);
  ObservationDrivenPolicy policy(env->spec());
  ASSERT_TRUE(RunEpisodes(env.get(), &policy, 9).ok());
  ASSERT_EQ(env->recorded().size(), 4u);
  size_t held = 0;
  for (const auto& rec : env->recorded()) {
    for (const auto& frame : rec.frames) {
      held += sizeof(frame) + frame.hunters.size() * sizeof(VehicleState) +
              frame.sonar.size() * sizeof(geometry::SonarReading) +
              (frame.information_ages.size() + frame.reward_terms.size()) * sizeof(float);
    }
  }
  for (int k = 0; k < env->num_envs(); ++k) {
    held += env->episode(k).trajectory().capacity() * sizeof(TrajectoryFrame);
  }
  EXPECT_GT(held, 0u);
  EXPECT_LE(held, env->recording_bytes_bound());
}

// The bound holds what the allocator hands out for the recording too (its
// headers and rounding of every frame's four vectors included): the heap in
// use with 4 kept episodes of 40 steps, less the same env's without any.
TEST(BatchTest, RecordingsHeapStaysWithinItsBound) {
  // In use: small blocks and mmapped ones.
  auto heap = [] {
    const struct mallinfo2 m = mallinfo2();
    return m.uordblks + m.hblkhd;
  };
  {
    const size_t before = heap();
    std::vector<std::vector<char>> probe(256, std::vector<char>(1024, 1));
    if (heap() < before + 256 * 1024) {
      GTEST_SKIP() << "this allocator (a sanitizer's) does not count its heap in mallinfo2";
    }
  }
  auto heap_with = [&](int keep) {
    const size_t before = heap();
    auto env = MakeEnv(3, 1, 0, keep, 40);
    ObservationDrivenPolicy policy(env->spec());
    EXPECT_TRUE(RunEpisodes(env.get(), &policy, 9).ok());
    const size_t in_use = heap() - before;
    return std::make_pair(in_use, env->recording_bytes_bound());
  };
  const auto [without, zero] = heap_with(0);
  const auto [with, bound] = heap_with(4);
  EXPECT_EQ(zero, 0u);
  ASSERT_GT(with, without);
  EXPECT_LE(with - without, bound) << "on the heap, against the bound";
}

// Finite actions of any size are clipped to [-1, 1] (docs/model.md#actions):
// ±1e30 steps exactly as ±1 does.
TEST(BatchTest, HugeActionsAreClippedToTheUnitBox) {
  auto huge = MakeEnv(2, 5);
  auto unit = MakeEnv(2, 5);
  BatchStep a, b;
  ASSERT_TRUE(huge->Reset(&a).ok());
  ASSERT_TRUE(unit->Reset(&b).ok());
  const size_t n = 2 * huge->spec().num_hunters * 3;
  std::vector<float> big(n), one(n);
  for (int t = 0; t < 20; ++t) {
    for (size_t k = 0; k < n; ++k) {
      const bool up = (k + t) % 3 != 0;
      big[k] = up ? 1e30f : -1e30f;
      one[k] = up ? 1.0f : -1.0f;
    }
    ASSERT_TRUE(huge->Step(big, &a).ok());
    ASSERT_TRUE(unit->Step(one, &b).ok());
    ASSERT_EQ(a.observation, b.observation) << t;
    ASSERT_EQ(a.reward, b.reward) << t;
  }
}

TEST(BatchTest, AutoResetKeepsTheSeedSequence) {
  auto env = MakeEnv(3, 500, 0, 0, /*max_steps=*/7);
  const int h = env->spec().num_hunters, d = env->spec().observation_size();
  BatchStep step;
  ASSERT_TRUE(env->Reset(&step).ok());
  EXPECT_EQ(step.episode, (std::vector<int64_t>{0, 1, 2}));
  std::vector<float> zero(3 * h * 3, 0.0f);
  std::vector<float> last_obs;
  for (int t = 0; t < 7; ++t) {
    last_obs = step.observation;
    ASSERT_TRUE(env->Step(zero, &step).ok());
  }
  // All three timed out together in step 7 and restarted as episodes 3, 4, 5.
  ASSERT_EQ(step.ended.size(), 3u);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(step.ended[k].episode, k);
    EXPECT_EQ(step.ended[k].seed, 500u + k);
    EXPECT_EQ(step.ended[k].outcome, Outcome::kTimeout);
    EXPECT_TRUE(step.truncated[k]);
    EXPECT_FALSE(step.terminated[k]);
  }
  EXPECT_EQ(step.episode, (std::vector<int64_t>{3, 4, 5}));
  // observation is the next episode's first; it equals a fresh start with seed 503.
  auto fresh = MakeEnv(1, 503);
  BatchStep first;
  ASSERT_TRUE(fresh->Reset(&first).ok());
  EXPECT_TRUE(
      std::equal(first.observation.begin(), first.observation.end(), step.observation.begin()));
  // final_observation is the ended episode's last, not the new one's first.
  EXPECT_FALSE(std::equal(first.observation.begin(), first.observation.end(),
                          step.final_observation.begin()));
  EXPECT_EQ(step.final_observation.size(), step.observation.size());
  EXPECT_EQ(static_cast<int>(step.observation.size()), 3 * h * d);
}

TEST(BatchTest, ExplicitResetOfChosenEnvs) {
  auto env = MakeEnv(3, 10);
  BatchStep step;
  ASSERT_TRUE(env->Reset(&step).ok());
  ASSERT_TRUE(env->ResetEnvs({2, 0}, &step).ok());
  EXPECT_EQ(step.episode, (std::vector<int64_t>{4, 1, 3}));
  EXPECT_EQ(env->ResetEnvs({3}, &step).code(), absl::StatusCode::kInvalidArgument);
  auto repeated = env->ResetEnvs({1, 1}, &step);
  EXPECT_NE(repeated.message().find("repeated"), std::string::npos);
}

TEST(BatchTest, BadActionsAreRejectedWithoutChangingState) {
  auto env = MakeEnv(2, 3);
  auto twin = MakeEnv(2, 3);
  const int h = env->spec().num_hunters;
  BatchStep a, b;
  ASSERT_TRUE(env->Reset(&a).ok());
  ASSERT_TRUE(twin->Reset(&b).ok());
  std::vector<float> actions(2 * h * 3, 0.5f);
  auto bad = actions;
  bad[1 * h * 3 + 2 * 3 + 1] = std::nanf("");
  auto status = env->Step(bad, &a);
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find("actions[1][2][1]"), std::string::npos) << status.message();
  bad.resize(5);
  EXPECT_NE(env->Step(bad, &a).message().find("expected 36"), std::string::npos);
  ASSERT_TRUE(env->Step(actions, &a).ok());
  ASSERT_TRUE(twin->Step(actions, &b).ok());
  EXPECT_EQ(a.observation, b.observation);
  // Finite values outside [−1, 1] are clipped, not rejected.
  std::vector<float> big(2 * h * 3, 50.0f);
  EXPECT_TRUE(env->Step(big, &a).ok());
}

TEST(BatchTest, ThousandRandomEpisodesNeverCrashOrProduceNaN) {
  BatchConfig config;
  config.num_envs = 32;
  config.seed = 9;
  config.num_threads = 1;
  config.episode.jitter = true;
  config.episode.reward = RewardPreset::kShaped;
  auto env = *LocalBatchedEnv::Create(Training(), config);
  RandomPolicy policy(env->spec(), 1);
  long long checked = 0;
  bool finite = true;
  auto check = [&](const BatchStep& s) {
    for (float v : s.observation) finite &= std::isfinite(v);
    for (float v : s.reward) finite &= std::isfinite(v);
    for (float v : s.global_state) finite &= std::isfinite(v);
    checked += s.observation.size();
  };
  auto results = RunEpisodes(env.get(), &policy, 1000, check);
  ASSERT_TRUE(results.ok());
  EXPECT_TRUE(finite);
  EXPECT_GT(checked, 0);
  const EvaluationSummary summary = Summarize(*results);
  EXPECT_EQ(summary.success.trials, 1000);
  int counted = 0;
  for (int c : summary.outcome_counts) counted += c;
  EXPECT_EQ(counted, 1000);
  EXPECT_EQ(summary.outcome_counts[0], 0) << "every episode ended";
}

TEST(EvaluationTest, WilsonInterval) {
  const Proportion p = WilsonInterval(867, 1000);
  EXPECT_NEAR(p.rate, 0.867, 1e-12);
  EXPECT_NEAR(p.low, 0.8447, 5e-4);
  EXPECT_NEAR(p.high, 0.8863, 5e-4);
  const Proportion zero = WilsonInterval(0, 50);
  EXPECT_NEAR(zero.low, 0.0, 1e-12);
  EXPECT_NEAR(zero.high, 0.0713, 5e-4);
}

}  // namespace
}  // namespace auvhunt::sim

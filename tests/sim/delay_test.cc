// Acoustic delay (docs/model.md#acoustic-links-and-delay): which step a hunter
// sees of its collaborators.
#include "sim/delay.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "geometry/scenarios.h"
#include "sim/acoustic_links.h"
#include "sim/local_batched_env.h"
#include "sim/policy.h"

namespace auvhunt::sim {
namespace {

TEST(DelayTest, ObservedStepFollowsLatencyPeriodAndWarmup) {
  struct Case {
    int latency, period;
    Warmup warmup;
    int t, expected;
  };
  const Case cases[] = {
      // paper (2, 1): true states for t < 2, then t − 2.
      {2, 1, Warmup::kTrue, 0, 0},
      {2, 1, Warmup::kTrue, 1, 1},
      {2, 1, Warmup::kTrue, 2, 0},
      {2, 1, Warmup::kTrue, 3, 1},
      {2, 1, Warmup::kTrue, 10, 8},
      // warm-up hold: the start state until the first packet.
      {2, 1, Warmup::kHold, 0, 0},
      {2, 1, Warmup::kHold, 1, 0},
      {2, 1, Warmup::kHold, 2, 0},
      {2, 1, Warmup::kHold, 3, 1},
      // sample_and_hold (0, 2): even steps only.
      {0, 2, Warmup::kTrue, 0, 0},
      {0, 2, Warmup::kTrue, 1, 0},
      {0, 2, Warmup::kTrue, 2, 2},
      {0, 2, Warmup::kTrue, 3, 2},
      // acoustic (2, 2).
      {2, 2, Warmup::kTrue, 1, 1},
      {2, 2, Warmup::kTrue, 2, 0},
      {2, 2, Warmup::kTrue, 3, 0},
      {2, 2, Warmup::kTrue, 4, 2},
      {2, 2, Warmup::kTrue, 5, 2},
      // no delay: always now.
      {0, 1, Warmup::kTrue, 0, 0},
      {0, 1, Warmup::kTrue, 7, 7},
  };
  for (const Case& c : cases) {
    const DelayConfig config{c.latency, c.period, c.warmup};
    EXPECT_EQ(ObservedStep(config, c.t), c.expected)
        << "L=" << c.latency << " P=" << c.period << " t=" << c.t;
    EXPECT_LE(InformationAge(config, c.t), MaxAge(config));
  }
}

// The step link (i ← j) holds at each of `steps` steps, for one seed.
std::vector<std::vector<int>> LinkSteps(const DelayConfig& config, int hunters, int steps,
                                        uint64_t seed) {
  AcousticLinks links(config, hunters);
  links.Reset(seed);
  std::vector<std::vector<int>> seen(steps);
  for (int t = 0; t < steps; ++t) {
    if (t > 0) links.Advance();
    for (int i = 0; i < hunters; ++i) {
      for (int j = 0; j < hunters; ++j) {
        if (i != j) seen[t].push_back(links.ObservedStep(i, j));
      }
    }
  }
  return seen;
}

TEST(AcousticLinksTest, LosslessLinksAllSeeTheUniformStep) {
  for (const DelayConfig config :
       {DelayConfig{2, 1, Warmup::kTrue}, DelayConfig{2, 2, Warmup::kHold},
        DelayConfig{0, 1, Warmup::kTrue}}) {
    const auto seen = LinkSteps(config, 3, 20, 7);
    for (int t = 0; t < 20; ++t) {
      for (int s : seen[t]) EXPECT_EQ(s, ObservedStep(config, t)) << "t=" << t;
    }
  }
}

TEST(AcousticLinksTest, LossDropsPacketsPerLinkAtTheConfiguredRate) {
  DelayConfig config{2, 1, Warmup::kTrue};
  config.loss_probability = 0.3;
  const int hunters = 4, steps = 400;
  const auto seen = LinkSteps(config, hunters, steps, 11);
  // A link's step only moves forward, never past t − L; each advance to a
  // new step means a packet arrived. Count the arrivals (of steps ≥ 1).
  int arrivals = 0, differing = 0;
  for (size_t link = 0; link < seen[0].size(); ++link) {
    for (int t = 2; t < steps; ++t) {
      EXPECT_LE(seen[t][link], t - 2);
      if (t > 2) {
        EXPECT_GE(seen[t][link], seen[t - 1][link]);
      }
      if (t > 2 && seen[t][link] != seen[t - 1][link]) ++arrivals;
      if (seen[t][link] != seen[t][0]) ++differing;
    }
  }
  const double sent = static_cast<double>(seen[0].size()) * (steps - 3);
  EXPECT_NEAR(arrivals / sent, 0.7, 0.03);
  EXPECT_GT(differing, 0) << "links lose their packets independently";
  // Deterministic in the seed, different across seeds.
  EXPECT_EQ(LinkSteps(config, hunters, steps, 11), seen);
  EXPECT_NE(LinkSteps(config, hunters, steps, 12), seen);
}

TEST(AcousticLinksTest, ExtraLatencyDelaysWithinItsBoundAndKeepsTheNewest) {
  DelayConfig config{2, 1, Warmup::kTrue};
  config.extra_latency_max = 3;
  const auto seen = LinkSteps(config, 3, 200, 5);
  std::vector<int> ages;
  for (int t = 2; t < 200; ++t) {
    for (size_t link = 0; link < seen[t].size(); ++link) {
      const int age = t - seen[t][link];
      EXPECT_GE(age, 2);
      EXPECT_LE(age, 2 + 3) << "without loss a packet is at most L + max late";
      if (t > 2) {
        EXPECT_GE(seen[t][link], seen[t - 1][link]) << "an older packet never replaces a newer";
      }
      ages.push_back(age);
    }
  }
  EXPECT_EQ(*std::min_element(ages.begin(), ages.end()), 2);
  EXPECT_GE(*std::max_element(ages.begin(), ages.end()), 4);
}

// The per-link path with a loss that never happens sees exactly what the
// uniform delay shows, episode after episode.
TEST(DelayTest, ALinkThatNeverLosesEqualsTheUniformDelay) {
  auto world = *geometry::World::Build(*geometry::LoadScenario("learn-chase"));
  BatchConfig config;
  config.num_envs = 3;
  config.seed = 5;
  config.episode.jitter = true;
  config.episode.max_steps = 30;
  auto uniform = *LocalBatchedEnv::Create(world, config);
  config.episode.delay.loss_probability = 1e-15;
  auto per_link = *LocalBatchedEnv::Create(world, config);
  BatchStep a, b;
  ASSERT_TRUE(uniform->Reset(&a).ok());
  ASSERT_TRUE(per_link->Reset(&b).ok());
  RandomPolicy policy(uniform->spec(), 3);
  std::vector<float> actions;
  for (int t = 0; t < 100; ++t) {
    policy.Act(a, &actions);
    ASSERT_TRUE(uniform->Step(actions, &a).ok());
    ASSERT_TRUE(per_link->Step(actions, &b).ok());
    ASSERT_EQ(a.observation, b.observation) << "t=" << t;
    ASSERT_EQ(a.final_observation, b.final_observation) << "t=" << t;
    ASSERT_EQ(a.information_age, b.information_age) << "t=" << t;
    ASSERT_EQ(a.reward, b.reward) << "t=" << t;
  }
}

TEST(DelayTest, LossyChannelSettingsAreValidated) {
  EpisodeConfig config;
  config.delay.loss_probability = 1.0;
  EXPECT_NE(config.Validate().message().find("delay.loss_probability"), std::string::npos);
  config.delay.loss_probability = -0.1;
  EXPECT_NE(config.Validate().message().find("delay.loss_probability"), std::string::npos);
  config.delay.loss_probability = 0.2;
  config.delay.extra_latency_max = -1;
  EXPECT_NE(config.Validate().message().find("delay.extra_latency_max"), std::string::npos);
  config.delay.extra_latency_max = 101;
  EXPECT_NE(config.Validate().message().find("delay.extra_latency_max"), std::string::npos);
  config.delay.extra_latency_max = 3;
  EXPECT_TRUE(config.Validate().ok());
}

// Runs one env with forward actions and checks each hunter's view of each
// collaborator against the true positions recorded in the global state at
// the step its reported information age names; on a uniform channel that
// step is ObservedStep(delay, t). Returns the ages seen.
std::set<int> CheckObservedPositionsMatch(const DelayConfig& delay, int steps = 15) {
  auto world = *geometry::World::Build(*geometry::LoadScenario("training"));
  BatchConfig config;
  config.episode.delay = delay;
  auto env = *LocalBatchedEnv::Create(world, config);
  const EnvSpec& spec = env->spec();
  const int h = spec.num_hunters, d = spec.observation_size();
  std::vector<std::vector<float>> globals;
  std::set<int> ages_seen;
  BatchStep step;
  EXPECT_TRUE(env->Reset(&step).ok());
  std::vector<float> actions(h * 3, 0.0f);
  for (int i = 0; i < h; ++i) actions[i * 3] = 1.0f;  // speed up: positions change
  for (int t = 0; t < steps; ++t) {
    globals.push_back(step.global_state);
    for (int i = 0; i < h; ++i) {
      const float* o = step.observation.data() + i * d;
      const float* me = globals[t].data() + i * 7;
      for (int k = 1; k < h; ++k) {
        const int j = (i + k) % h;
        const int age = static_cast<int>(step.information_age[i * (h - 1) + k - 1]);
        if (IsUniform(delay)) {
          EXPECT_EQ(age, t - ObservedStep(delay, t));
        }
        EXPECT_GE(age, 0);
        EXPECT_LE(age, t);
        if (age < 0 || age > t) return ages_seen;
        ages_seen.insert(age);
        const float* mate = globals[t - age].data() + j * 7;
        const double dx = mate[0] - me[0], dy = mate[1] - me[1], dz = mate[2] - me[2];
        const float* slot = o + 7 + 3 * (k - 1);
        EXPECT_NEAR(slot[0], std::atan2(dy, dx) / M_PI, 1e-5) << "t=" << t;
        EXPECT_NEAR(slot[1], std::hypot(dx, dy) / 500.0, 1e-5) << "t=" << t;
        EXPECT_NEAR(slot[2], dz / 200.0, 1e-5) << "t=" << t;
      }
    }
    EXPECT_TRUE(env->Step(actions, &step).ok());
  }
  return ages_seen;
}

TEST(DelayTest, ObservationShowsExactlyTheDelayedStep) {
  CheckObservedPositionsMatch({2, 1, Warmup::kTrue});
  CheckObservedPositionsMatch({2, 2, Warmup::kTrue});
  CheckObservedPositionsMatch({3, 1, Warmup::kHold});
  CheckObservedPositionsMatch({0, 2, Warmup::kTrue});
}

TEST(DelayTest, NoDelayEqualsTheOracle) { CheckObservedPositionsMatch({0, 1, Warmup::kTrue}); }

TEST(DelayTest, LossyEpisodesShowEachLinkItsOwnStepAndReportIt) {
  DelayConfig delay{2, 1, Warmup::kTrue};
  delay.loss_probability = 0.5;
  delay.extra_latency_max = 2;
  EXPECT_GT(CheckObservedPositionsMatch(delay, 30).size(), 4u) << "loss and jitter spread the ages";
}

}  // namespace
}  // namespace auvhunt::sim

// Acoustic delay (SPEC §3.5): which step a hunter sees of its collaborators.
#include "sim/delay.h"

#include <gtest/gtest.h>

#include "geometry/scenarios.h"
#include "sim/local_batched_env.h"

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

// Runs one env with zero actions and checks each hunter's view of each
// collaborator against the true positions recorded in the global state.
void CheckObservedPositionsMatch(const DelayConfig& delay) {
  auto world = *geometry::World::Build(*geometry::LoadScenario("training"));
  BatchConfig config;
  config.episode.delay = delay;
  auto env = *LocalBatchedEnv::Create(world, config);
  const EnvSpec& spec = env->spec();
  const int h = spec.num_hunters, d = spec.observation_size();
  std::vector<std::vector<float>> globals;
  BatchStep step;
  ASSERT_TRUE(env->Reset(&step).ok());
  std::vector<float> actions(h * 3, 0.0f);
  for (int i = 0; i < h; ++i) actions[i * 3] = 1.0f;  // speed up: positions change
  for (int t = 0; t < 15; ++t) {
    globals.push_back(step.global_state);
    const int seen = ObservedStep(delay, t);
    for (int i = 0; i < h; ++i) {
      const float* o = step.observation.data() + i * d;
      const float* me = globals[t].data() + i * 7;
      for (int k = 1; k < h; ++k) {
        const int j = (i + k) % h;
        const float* mate = globals[seen].data() + j * 7;
        const double dx = mate[0] - me[0], dy = mate[1] - me[1], dz = mate[2] - me[2];
        const float* slot = o + 7 + 3 * (k - 1);
        EXPECT_NEAR(slot[0], std::atan2(dy, dx) / M_PI, 1e-5) << "t=" << t;
        EXPECT_NEAR(slot[1], std::hypot(dx, dy) / 500.0, 1e-5) << "t=" << t;
        EXPECT_NEAR(slot[2], dz / 200.0, 1e-5) << "t=" << t;
      }
      const float* ages = step.information_age.data() + i * (h - 1);
      EXPECT_EQ(ages[0], t - seen);
    }
    ASSERT_TRUE(env->Step(actions, &step).ok());
  }
}

TEST(DelayTest, ObservationShowsExactlyTheDelayedStep) {
  CheckObservedPositionsMatch({2, 1, Warmup::kTrue});
  CheckObservedPositionsMatch({2, 2, Warmup::kTrue});
  CheckObservedPositionsMatch({3, 1, Warmup::kHold});
  CheckObservedPositionsMatch({0, 2, Warmup::kTrue});
}

TEST(DelayTest, NoDelayEqualsTheOracle) { CheckObservedPositionsMatch({0, 1, Warmup::kTrue}); }

}  // namespace
}  // namespace auvhunt::sim

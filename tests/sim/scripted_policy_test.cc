// The scripted reference policy: it acts only on observations, its actions
// are valid, and it does better than random actions.
#include "sim/scripted_policy.h"

#include <gtest/gtest.h>

#include <cmath>

#include "geometry/scenarios.h"
#include "sim/evaluation.h"
#include "sim/local_batched_env.h"

namespace auvhunt::sim {
namespace {

TEST(ScriptedPolicyTest, ActionsAreInRangeAndDeterministic) {
  auto world = *geometry::World::Build(*geometry::LoadScenario("training"));
  BatchConfig config;
  config.num_envs = 2;
  auto env = *LocalBatchedEnv::Create(world, config);
  ScriptedPolicy a(env->spec());
  ScriptedPolicy b(env->spec());
  BatchStep step;
  ASSERT_TRUE(env->Reset(&step).ok());
  std::vector<float> x, y;
  for (int t = 0; t < 50; ++t) {
    a.Act(step, &x);
    b.Act(step, &y);
    ASSERT_EQ(x, y);
    for (float v : x) {
      ASSERT_GE(v, -1.0f);
      ASSERT_LE(v, 1.0f);
    }
    ASSERT_TRUE(env->Step(x, &step).ok());
  }
}

TEST(ScriptedPolicyTest, ClosesInOnTheEvader) {
  auto world = *geometry::World::Build(*geometry::LoadScenario("training"));
  BatchConfig config;
  config.keep_trajectories = 1;
  auto env = *LocalBatchedEnv::Create(world, config);
  ScriptedPolicy policy(env->spec());
  ASSERT_TRUE(RunEpisodes(env.get(), &policy, 1).ok());
  const auto& frames = env->recorded().back().frames;
  auto mean_distance = [](const TrajectoryFrame& f) {
    double sum = 0;
    for (const auto& h : f.hunters) sum += (h.position - f.evader).norm();
    return sum / f.hunters.size();
  };
  const double start = mean_distance(frames.front());
  double closest = start;
  for (const auto& f : frames) closest = std::min(closest, mean_distance(f));
  EXPECT_LT(closest, 0.5 * start);
}

// scripted-memoryless acts on its observation alone: a policy that has
// followed the episode from its start and one that sees only the present
// step give the same actions, bit for bit (the default scripted hunters,
// which remember, do not).
TEST(ScriptedPolicyTest, TheMemorylessVariantActsOnItsObservationAlone) {
  const auto layout = *geometry::LoadScenario("training");
  auto world = *geometry::World::Build(layout);
  BatchConfig config;
  config.num_envs = 2;
  config.episode.jitter = true;
  auto env = *LocalBatchedEnv::Create(world, config);
  const auto memoryless = *ScriptedVariant("scripted-memoryless", layout.capture);
  ScriptedPolicy followed(env->spec(), memoryless), remembering(env->spec());
  BatchStep step;
  ASSERT_TRUE(env->Reset(&step).ok());
  std::vector<float> a, b, c, d;
  int differed = 0;
  for (int t = 0; t < 120; ++t) {
    followed.Act(step, &a);
    remembering.Act(step, &c);
    ScriptedPolicy fresh(env->spec(), memoryless), fresh_remembering(env->spec());
    fresh.Act(step, &b);
    fresh_remembering.Act(step, &d);
    ASSERT_EQ(a, b) << "step " << t;
    differed += c != d;
    ASSERT_TRUE(env->Step(a, &step).ok());
  }
  EXPECT_GT(differed, 0) << "the default scripted hunters use their memory";
}

TEST(ScriptedPolicyTest, TheRingProgressObservationIsWhatTheScriptedHuntersRemember) {
  const auto layout = *geometry::LoadScenario("training");
  auto world = *geometry::World::Build(layout);
  BatchConfig config;
  config.num_envs = 2;
  config.episode.jitter = true;
  config.episode.ring_progress = true;
  auto env = *LocalBatchedEnv::Create(world, config);
  const int h = env->spec().num_hunters, d = env->spec().observation_size();
  ASSERT_EQ(env->spec().observation.back().name, "ring.progress");
  ScriptedPolicy scripted(env->spec());
  BatchStep step;
  ASSERT_TRUE(env->Reset(&step).ok());
  std::vector<float> actions;
  double most = 0.0;
  int captures = 0;
  for (int t = 0; t < 400 && captures == 0; ++t) {
    scripted.Act(step, &actions);
    for (int k = 0; k < 2; ++k) {
      for (int i = 0; i < h; ++i) {
        const float seen = step.observation[(static_cast<size_t>(k) * h + i) * d + d - 1];
        ASSERT_EQ(seen, static_cast<float>(scripted.progress(k, i)))
            << "step " << t << ", env " << k << ", hunter " << i;
        most = std::max(most, static_cast<double>(seen));
      }
    }
    ASSERT_TRUE(env->Step(actions, &step).ok());
    for (auto outcome : step.outcome) captures += outcome == Outcome::kCapture;
  }
  EXPECT_EQ(most, 1.0) << "the ring closes before the capture";
  EXPECT_GT(captures, 0);
}

}  // namespace
}  // namespace auvhunt::sim

namespace auvhunt::sim {
namespace {

TEST(ScriptedVariantTest, FitSizesTheClosedRingToTheCaptureRadius) {
  geometry::CaptureSpec capture;
  capture.radius_m = 20;
  auto fit = ScriptedVariant("scripted-fit", capture);
  ASSERT_TRUE(fit.ok()) << fit.status();
  EXPECT_LE(std::hypot(fit->pursuit.capture_radius_m, fit->pursuit.capture_layer_m), 17.0 + 1e-9);
  // The default ring already fits 40 m: never scaled up.
  capture.radius_m = 100;
  auto wide = ScriptedVariant("scripted-fit", capture);
  EXPECT_EQ(wide->pursuit.capture_radius_m, ScriptedPolicyConfig{}.pursuit.capture_radius_m);
  auto reactive = ScriptedVariant("scripted-reactive", capture);
  ASSERT_TRUE(reactive.ok()) << reactive.status();
  EXPECT_EQ(reactive->max_obstacle_hits, 0);
  EXPECT_FALSE(reactive->forget_motion || reactive->fit_progress);
  const auto nomotion = *ScriptedVariant("scripted-nomotion", capture);
  EXPECT_TRUE(nomotion.forget_motion && !nomotion.fit_progress);
  const auto noprogress = *ScriptedVariant("scripted-noprogress", capture);
  EXPECT_TRUE(!noprogress.forget_motion && noprogress.fit_progress);
  const auto memoryless = *ScriptedVariant("scripted-memoryless", capture);
  EXPECT_TRUE(memoryless.forget_motion && memoryless.fit_progress);
  EXPECT_EQ(memoryless.max_obstacle_hits, 0);
  for (const char* name :
       {"scripted-reactive", "scripted-nomotion", "scripted-noprogress", "scripted-memoryless"}) {
    EXPECT_TRUE(IsScriptedVariant(name)) << name;
  }
  const absl::Status bad = ScriptedVariant("scripted-wide", capture).status();
  EXPECT_NE(bad.message().find("--policy"), std::string::npos) << bad;
}

}  // namespace
}  // namespace auvhunt::sim

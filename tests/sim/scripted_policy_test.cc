// The scripted reference policy: it acts only on observations, its actions
// are valid, and it does better than random actions.
#include "sim/scripted_policy.h"

#include <gtest/gtest.h>

#include <cmath>

#include "geometry/scenarios.h"
#include "sim/evaluation.h"
#include "sim/local_batched_env.h"
#include "sim/policy_names.h"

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

// Captures of `count` frozen-protocol episodes (jitter, seeds 1 000 000 + e)
// of `variant` on the layouts `worlds` (episode e on layout e mod size).
int FrozenCaptures(const std::vector<std::shared_ptr<const geometry::World>>& worlds,
                   const std::string& variant, int count) {
  BatchConfig config;
  config.num_envs = 8;
  config.seed = 1000000;
  config.episode.jitter = true;
  auto env = *LocalBatchedEnv::Create(worlds, config);
  ScriptedPolicy policy(env->spec(), *ScriptedVariant(variant, worlds[0]->layout().capture));
  const auto episodes = *RunEpisodes(env.get(), &policy, count);
  int captures = 0;
  for (const auto& e : episodes) captures += e.outcome == Outcome::kCapture;
  return captures;
}

// The worlds of a scenario name or a gen:SEED:COUNT set.
std::vector<std::shared_ptr<const geometry::World>> Worlds(const std::string& name) {
  std::vector<geometry::Layout> layouts;
  if (geometry::IsGeneratedSetName(name)) {
    layouts = *geometry::LoadLayoutSet(name);
  } else {
    layouts.push_back(*geometry::LoadScenario(name));
  }
  std::vector<std::shared_ptr<const geometry::World>> worlds;
  for (const auto& layout : layouts) {
    worlds.push_back(*geometry::World::Build(layout));
  }
  return worlds;
}

// scripted-v2 holds up where the scripted hunters fall apart: on test-a
// (11 % for scripted over 1000 frozen episodes, RESULTS.md) and on generated
// layouts neither was tuned on.
TEST(ScriptedPolicyTest, TheV2HuntersCaptureOnLayoutsTheScriptedOnesFailOn) {
  const auto test_a = Worlds("test-a");
  const int v1 = FrozenCaptures(test_a, "scripted", 24);
  const int v2 = FrozenCaptures(test_a, "scripted-v2", 24);
  EXPECT_GE(v2, 16) << "scripted-v2 on test-a";
  EXPECT_GT(v2, v1 + 8) << "scripted " << v1 << " of 24";
  const auto generated = Worlds("gen:6000000:24");
  const int g1 = FrozenCaptures(generated, "scripted", 24);
  const int g2 = FrozenCaptures(generated, "scripted-v2", 24);
  EXPECT_GE(g2, 14) << "scripted-v2 on gen:6000000:24";
  EXPECT_GT(g2, g1 + 6) << "scripted " << g1 << " of 24";
}

// The longest run of steps hunter `hunter` stays horizontally within
// `radius` of where the run began.
int LongestStandstill(const std::vector<TrajectoryFrame>& frames, int hunter, double radius) {
  int longest = 0;
  size_t start = 0;
  for (size_t t = 1; t < frames.size(); ++t) {
    const Vec3& anchor = frames[start].hunters[hunter].position;
    if (Flat(frames[t].hunters[hunter].position - anchor).norm() > radius) start = t;
    longest = std::max(longest, static_cast<int>(t - start));
  }
  return longest;
}

// Test-a's frozen episode 1: the scripted hunter A is held against W1's east
// face, its slot behind the face, for the rest of the episode (the push off
// the face and the pull to the slot cancel; it only moves up and down).
// scripted-v2 steers round the face first and never stands still that long.
TEST(ScriptedPolicyTest, TheV2HuntersAreNotHeldAgainstAFace) {
  const auto test_a = Worlds("test-a");
  auto pinned = [&](const std::string& variant) {
    BatchConfig config;
    config.num_envs = 1;
    config.seed = 1000001;
    config.episode.jitter = true;
    config.keep_trajectories = 1;
    auto env = *LocalBatchedEnv::Create(test_a, config);
    ScriptedPolicy policy(env->spec(), *ScriptedVariant(variant, test_a[0]->layout().capture));
    EXPECT_TRUE(RunEpisodes(env.get(), &policy, 1).ok());
    const auto& frames = env->recorded().back().frames;
    int longest = 0;
    for (int i = 0; i < env->spec().num_hunters; ++i) {
      longest = std::max(longest, LongestStandstill(frames, i, 5.0));
    }
    return longest;
  };
  EXPECT_GT(pinned("scripted"), 200) << "the case this test is about";
  EXPECT_LT(pinned("scripted-v2"), 60);
}

}  // namespace
}  // namespace auvhunt::sim

namespace auvhunt::sim {
namespace {

// Each "scripted-v2-without-PART" sets exactly its part back.
TEST(ScriptedVariantTest, EachV2AblationSetsOnePartBack) {
  const geometry::CaptureSpec capture;
  const ScriptedPolicyConfig v1 = *ScriptedVariant("scripted", capture);
  const ScriptedPolicyConfig v2 = *ScriptedVariant("scripted-v2", capture);
  auto parts = [](const ScriptedPolicyConfig& c) {
    return std::vector<double>{
        c.pursuit.ready_distance_m,       double(c.pursuit.close_when_committed),
        c.pursuit.steer_offset_m,         c.pursuit.closing_reach_m,
        double(c.pursuit.balance_layers), c.pursuit.layer_stagger_m,
        double(c.steer_before_pushes)};
  };
  const std::vector<double> old = parts(v1), all = parts(v2);
  const char* names[] = {"early-close", "keep-closing", "steer",      "depth-lag",
                         "balance",     "stagger",      "steer-first"};
  for (int k = 0; k < 7; ++k) {
    ASSERT_NE(old[k], all[k]) << names[k];
    const std::string name = std::string("scripted-v2-without-") + names[k];
    ASSERT_TRUE(IsScriptedVariant(name)) << name;
    const std::vector<double> got = parts(*ScriptedVariant(name, capture));
    for (int j = 0; j < 7; ++j) EXPECT_EQ(got[j], j == k ? old[j] : all[j]) << name << " " << j;
  }
  EXPECT_FALSE(IsScriptedVariant("scripted-v2-without-"));
  EXPECT_FALSE(IsScriptedVariant("scripted-v2-without-speed"));
  const absl::Status bad = ScriptedVariant("scripted-v2-without-speed", capture).status();
  EXPECT_NE(bad.message().find("--policy"), std::string::npos) << bad;
}

// An earlier name reads as today's: "scripted" is scripted-v1, the list
// names today's only, and no other name is touched.
TEST(ScriptedVariantTest, TheEarlierNameIsTheFirstHunters) {
  const geometry::CaptureSpec capture;
  EXPECT_EQ(CanonicalPolicyName("scripted"), "scripted-v1");
  EXPECT_EQ(CanonicalPolicyName("ompl"), "ompl-v1");
  for (const char* name : {"scripted-v2", "scripted-fit", "ompl-v2", "learned", ""}) {
    EXPECT_EQ(CanonicalPolicyName(name), name);
    EXPECT_EQ(AliasNote("--policy", name), "");
  }
  EXPECT_TRUE(IsScriptedVariant("scripted"));
  EXPECT_TRUE(IsScriptedVariant("scripted-v1"));
  const ScriptedPolicyConfig old = *ScriptedVariant("scripted", capture);
  const ScriptedPolicyConfig v1 = *ScriptedVariant("scripted-v1", capture);
  EXPECT_EQ(old.pursuit.ready_distance_m, v1.pursuit.ready_distance_m);
  EXPECT_EQ(old.steer_before_pushes, v1.steer_before_pushes);
  EXPECT_EQ(old.max_obstacle_hits, v1.max_obstacle_hits);
  for (const ScriptedVariantInfo& v : ScriptedVariants()) EXPECT_NE(v.name, "scripted");
  EXPECT_EQ(AliasNote("--dagger", "scripted"),
            "note: --dagger \"scripted\" is the earlier name of scripted-v1 (the first scripted "
            "hunters; the best hunters here are scripted-v2)");
}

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

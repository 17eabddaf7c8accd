// The planner hunters: valid actions from observations that repeat exactly,
// also while other work keeps every core busy, and on training they capture.
#include "planning/planner_policy.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <thread>
#include <vector>

#include "geometry/scenarios.h"
#include "sim/evaluation.h"
#include "sim/local_batched_env.h"

namespace auvhunt::planning {
namespace {

// Two policies stepped in lockstep on test-a (2 envs, 60 steps) must give
// the same actions, all in [-1, 1]; returns the first one's actions.
std::vector<std::vector<float>> RunTwice(const PlannerPolicyConfig& pc, PlanStats* stats) {
  auto world = *geometry::World::Build(*geometry::LoadScenario("test-a"));
  sim::BatchConfig config;
  config.num_envs = 2;
  auto env = *sim::LocalBatchedEnv::Create(world, config);
  PlannerPolicy a(env->spec(), *world, pc);
  PlannerPolicy b(env->spec(), *world, pc);
  sim::BatchStep step;
  EXPECT_TRUE(env->Reset(&step).ok());
  std::vector<std::vector<float>> actions;
  std::vector<float> x, y;
  for (int t = 0; t < 60; ++t) {
    a.Act(step, &x);
    b.Act(step, &y);
    EXPECT_EQ(x, y) << "step " << t;
    for (float v : x) {
      EXPECT_GE(v, -1.0f);
      EXPECT_LE(v, 1.0f);
    }
    actions.push_back(x);
    EXPECT_TRUE(env->Step(x, &step).ok());
  }
  *stats = a.stats();
  return actions;
}

// Keeps `n` threads spinning (both cores of the test machine busy) until
// destroyed, for at most two minutes.
class BusyCores {
 public:
  explicit BusyCores(int n) {
    for (int i = 0; i < n; ++i) {
      threads_.emplace_back([this] {
        const auto end = std::chrono::steady_clock::now() + std::chrono::minutes(2);
        volatile double sink = 0.0;
        while (!stop_.load(std::memory_order_relaxed) && std::chrono::steady_clock::now() < end) {
          for (int k = 1; k < 100000; ++k) sink = sink + std::sqrt(static_cast<double>(k));
        }
      });
    }
  }
  ~BusyCores() {
    stop_ = true;
    for (auto& t : threads_) t.join();
  }

 private:
  std::atomic<bool> stop_{false};
  std::vector<std::thread> threads_;
};

TEST(PlannerPolicyTest, ActionsAreInRangeAndRepeatable) {
  PlanStats stats;
  RunTwice({}, &stats);
  EXPECT_GT(stats.plans, 0);
  EXPECT_GT(stats.ompl_plans, 0);  // W1 blocks hunter A's straight line
  EXPECT_EQ(stats.errors, 0);
}

// Under the iteration budget a run repeats however loaded the machine is:
// the same actions with both cores kept busy as on an idle machine, also
// with a budget small enough that plans run into it.
TEST(PlannerPolicyTest, RepeatsWhileBothCoresAreBusy) {
  PlannerPolicyConfig tight;
  tight.plan_iterations = 40;
  for (const PlannerPolicyConfig& pc : {PlannerPolicyConfig{}, tight}) {
    PlanStats idle_stats, busy_stats;
    const auto idle = RunTwice(pc, &idle_stats);
    std::vector<std::vector<float>> busy;
    {
      BusyCores spin(2);
      busy = RunTwice(pc, &busy_stats);
    }
    EXPECT_EQ(idle, busy) << pc.plan_iterations << " iterations";
    EXPECT_EQ(idle_stats.outcomes, busy_stats.outcomes);
    EXPECT_EQ(idle_stats.ompl_iterations, busy_stats.ompl_iterations);
    EXPECT_GT(idle_stats.ompl_plans, 0);
  }
  // The tight budget did stop plans.
  PlanStats stats;
  RunTwice(tight, &stats);
  EXPECT_EQ(stats.max_plan_iterations, tight.plan_iterations + 1);
}

// 16 frozen-protocol episodes (jitter, seeds 1 000 000 + e) of the planner
// hunters configured by `pc` on `scenario`.
sim::EvaluationSummary FrozenRun(const std::string& scenario, const PlannerPolicyConfig& pc) {
  auto world = *geometry::World::Build(*geometry::LoadScenario(scenario));
  sim::BatchConfig config;
  config.num_envs = 8;
  config.episode.jitter = true;
  config.seed = 1000000;
  auto env = *sim::LocalBatchedEnv::Create(world, config);
  PlannerPolicy policy(env->spec(), *world, pc);
  return sim::Summarize(*sim::RunEpisodes(env.get(), &policy, 16));
}

TEST(PlannerPolicyTest, CapturesOnTraining) {
  const sim::EvaluationSummary summary = FrozenRun("training", PlannerPolicyConfig{});
  // 1000-episode figure in RESULTS.md; here a floor well below it.
  EXPECT_GE(summary.success.successes, 4);
  EXPECT_LE(summary.outcome_counts[static_cast<int>(sim::Outcome::kObstacleCollision)], 3);
}

// On the v2 ring the planner hunters capture on test-a, where the original
// ring's capture about one episode in ten (RESULTS.md).
TEST(PlannerPolicyTest, TheV2RingCapturesOnTestA) {
  auto captures = [](const PlannerPolicyConfig& pc) {
    return FrozenRun("test-a", pc).success.successes;
  };
  PlannerPolicyConfig v2;
  v2.pursuit = sim::WithV2Closing(v2.pursuit);
  const int old = captures(PlannerPolicyConfig{}), now = captures(v2);
  EXPECT_GE(now, 5);
  EXPECT_GT(now, old + 2) << "original ring " << old << " of 16";
}

// Over a set of layouts, episode e plans on world e mod size: in the
// episode on the second layout, a policy given the set acts exactly as one
// given that layout alone, and in the first one it does not.
TEST(PlannerPolicyTest, PlansEachEpisodeOnItsOwnLayout) {
  std::vector<std::shared_ptr<const geometry::World>> worlds;
  const std::vector<geometry::Layout> layouts = *geometry::LoadLayoutSet("gen:5000000:2");
  for (const auto& layout : layouts) {
    worlds.push_back(*geometry::World::Build(layout));
  }
  sim::BatchConfig config;
  config.num_envs = 2;  // env k runs episode k, on layout k
  auto env = *sim::LocalBatchedEnv::Create(worlds, config);
  PlannerPolicy set(env->spec(), {worlds[0].get(), worlds[1].get()}, 0);
  PlannerPolicy second(env->spec(), *worlds[1]);
  sim::BatchStep step;
  ASSERT_TRUE(env->Reset(&step).ok());
  const int h = env->spec().num_hunters;
  std::vector<float> a, b;
  int first_differs = 0;
  for (int t = 0; t < 120; ++t) {
    ASSERT_EQ(step.episode[1], 1);
    set.Act(step, &a);
    second.Act(step, &b);
    ASSERT_TRUE(std::equal(a.begin() + 3 * h, a.end(), b.begin() + 3 * h)) << "step " << t;
    first_differs += !std::equal(a.begin(), a.begin() + 3 * h, b.begin());
    ASSERT_TRUE(env->Step(a, &step).ok());
    if (step.episode[0] != 0 || step.episode[1] != 1) break;
  }
  EXPECT_GT(first_differs, 0) << "the first layout's map differs from the second's";
}

}  // namespace
}  // namespace auvhunt::planning

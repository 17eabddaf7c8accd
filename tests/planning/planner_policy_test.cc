// The planner hunters: valid, repeatable actions from observations, and on
// training they capture.
#include "planning/planner_policy.h"

#include <gtest/gtest.h>

#include "geometry/scenarios.h"
#include "sim/evaluation.h"
#include "sim/local_batched_env.h"

namespace auvhunt::planning {
namespace {

TEST(PlannerPolicyTest, ActionsAreInRangeAndRepeatable) {
  auto world = *geometry::World::Build(*geometry::LoadScenario("test-a"));
  sim::BatchConfig config;
  config.num_envs = 2;
  auto env = *sim::LocalBatchedEnv::Create(world, config);
  PlannerPolicy a(env->spec(), *world, config.episode.vehicle);
  PlannerPolicy b(env->spec(), *world, config.episode.vehicle);
  sim::BatchStep step;
  ASSERT_TRUE(env->Reset(&step).ok());
  std::vector<float> x, y;
  for (int t = 0; t < 60; ++t) {
    a.Act(step, &x);
    b.Act(step, &y);
    ASSERT_EQ(x, y) << "step " << t;
    for (float v : x) {
      ASSERT_GE(v, -1.0f);
      ASSERT_LE(v, 1.0f);
    }
    ASSERT_TRUE(env->Step(x, &step).ok());
  }
  EXPECT_GT(a.stats().plans, 0);
  EXPECT_GT(a.stats().ompl_plans, 0);  // W1 blocks hunter A's straight line
  EXPECT_EQ(a.stats().errors, 0);
}

TEST(PlannerPolicyTest, CapturesOnTraining) {
  auto world = *geometry::World::Build(*geometry::LoadScenario("training"));
  sim::BatchConfig config;
  config.num_envs = 8;
  config.episode.jitter = true;
  config.seed = 1000000;
  auto env = *sim::LocalBatchedEnv::Create(world, config);
  PlannerPolicy policy(env->spec(), *world, config.episode.vehicle);
  auto results = sim::RunEpisodes(env.get(), &policy, 16);
  ASSERT_TRUE(results.ok());
  const sim::EvaluationSummary summary = sim::Summarize(*results);
  // 1000-episode figure in RESULTS.md; here a floor well below it.
  EXPECT_GE(summary.success.successes, 4);
  EXPECT_LE(summary.outcome_counts[static_cast<int>(sim::Outcome::kObstacleCollision)], 3);
}

}  // namespace
}  // namespace auvhunt::planning

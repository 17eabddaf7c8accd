// The path planner: paths never meet obstacles (checked densely by the
// world's own capsule query), invalid starts and goals are outcomes, bad
// requests are errors, and the time budget holds.
#include "planning/path_planner.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "geometry/scenarios.h"

namespace auvhunt::planning {
namespace {

std::shared_ptr<const geometry::World> Load(const char* name) {
  return *geometry::World::Build(*geometry::LoadScenario(name));
}

// Every segment checked by World::CheckMotion (FCL capsule along the
// segment's heading, samples ≤ half the capsule radius apart) and inside the
// volume.
void ExpectCollisionFree(const geometry::World& world, const std::vector<Vec3>& path) {
  ASSERT_GE(path.size(), 2u);
  for (size_t i = 0; i + 1 < path.size(); ++i) {
    const Vec3 d = path[i + 1] - path[i];
    const double heading = std::atan2(d.y(), d.x());
    const geometry::MotionCheck check =
        world.CheckMotion({path[i], heading}, {path[i + 1], heading});
    ASSERT_FALSE(check.collides) << "segment " << i << " from " << path[i].transpose() << " to "
                                 << path[i + 1].transpose();
    ASSERT_TRUE(world.InsideVolume(path[i]));
  }
}

TEST(PathPlannerTest, ParsesPlannerNames) {
  EXPECT_EQ(*ParsePlannerType("rrtconnect"), PlannerType::kRrtConnect);
  EXPECT_EQ(*ParsePlannerType("rrtstar"), PlannerType::kRrtStar);
  auto bad = ParsePlannerType("prm");
  EXPECT_EQ(bad.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(bad.status().message().find("planner"), std::string::npos);
}

TEST(PathPlannerTest, RandomQueriesGiveCollisionFreePaths) {
  for (const char* scenario : {"training", "test-a"}) {
    auto world = Load(scenario);
    ValidityChecker checker(*world);
    PathPlanner planner(checker);
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> xy(10.0, 490.0), z(10.0, 190.0);
    int searched = 0;
    for (int i = 0; i < 60; ++i) {
      PlanRequest request;
      do request.start = Vec3(xy(rng), xy(rng), z(rng));
      while (!checker.IsValid(request.start));
      do request.goal = Vec3(xy(rng), xy(rng), z(rng));
      while (!checker.IsValid(request.goal));
      request.seed = i;
      request.time_budget_s = 0.2;
      auto result = planner.Plan(request);
      ASSERT_TRUE(result.ok()) << result.status();
      ASSERT_EQ(result->outcome, PlanOutcome::kExact) << scenario << " query " << i;
      EXPECT_LT((result->path.back() - request.goal).norm(), 0.5 + 1e-9);
      EXPECT_EQ(result->path.front(), request.start);
      EXPECT_NEAR(result->length, PathLength(result->path), 1e-9);
      ExpectCollisionFree(*world, result->path);
      searched += !result->direct;
    }
    EXPECT_GT(searched, 5) << scenario;  // some queries needed OMPL
  }
}

TEST(PathPlannerTest, RoutesAroundAWallWithBothPlanners) {
  auto world = Load("training");
  ValidityChecker checker(*world);
  PathPlanner planner(checker);
  for (PlannerType type : {PlannerType::kRrtConnect, PlannerType::kRrtStar}) {
    PlanRequest request;
    request.start = Vec3(160.0, 170.0, 100.0);  // south of W1
    request.goal = Vec3(160.0, 230.0, 100.0);   // north of it
    request.planner = type;
    request.time_budget_s = 0.5;
    auto result = planner.Plan(request);
    ASSERT_TRUE(result.ok());
    EXPECT_EQ(result->outcome, PlanOutcome::kExact) << PlannerTypeName(type);
    EXPECT_FALSE(result->direct);
    EXPECT_GT(result->length, 60.0);
    ExpectCollisionFree(*world, result->path);
  }
}

TEST(PathPlannerTest, InvalidStartAndGoalAreOutcomes) {
  auto world = Load("training");
  ValidityChecker checker(*world);
  PathPlanner planner(checker);
  struct Case {
    Vec3 start, goal;
    PlanOutcome outcome;
  } cases[] = {
      {Vec3(160, 200, 100), Vec3(300, 450, 100), PlanOutcome::kInvalidStart},  // inside W1
      {Vec3(300, 450, 100), Vec3(160, 200, 100), PlanOutcome::kInvalidGoal},
      {Vec3(300, 450, 100), Vec3(300, 450, 250), PlanOutcome::kInvalidGoal},  // below the seabed
      {Vec3(-5, 450, 100), Vec3(300, 450, 100), PlanOutcome::kInvalidStart},
  };
  for (const Case& c : cases) {
    PlanRequest request;
    request.start = c.start;
    request.goal = c.goal;
    auto result = planner.Plan(request);
    ASSERT_TRUE(result.ok());
    EXPECT_EQ(result->outcome, c.outcome) << PlanOutcomeName(result->outcome);
    EXPECT_TRUE(result->path.empty());
  }
}

TEST(PathPlannerTest, BadRequestsAreErrors) {
  auto world = Load("training");
  ValidityChecker checker(*world);
  PathPlanner planner(checker);
  PlanRequest request;
  request.start = Vec3(300, 450, 100);
  request.goal = Vec3(310, 450, 100);
  request.time_budget_s = 0.0;
  EXPECT_NE(planner.Plan(request).status().message().find("time_budget_s"), std::string::npos);
  request.time_budget_s = 11.0;
  EXPECT_EQ(planner.Plan(request).status().code(), absl::StatusCode::kInvalidArgument);
  request.time_budget_s = 0.01;
  request.start.x() = std::nan("");
  EXPECT_NE(planner.Plan(request).status().message().find("start"), std::string::npos);
}

TEST(PathPlannerTest, RespectsTheBudget) {
  auto world = Load("training");
  ValidityChecker checker(*world);
  PathPlanner planner(checker);
  // An unreachable goal: walled off by a shell of keep-out spheres 20 m
  // round it, so the goal itself stays valid.
  PlanRequest request;
  request.start = Vec3(60.0, 60.0, 100.0);
  request.goal = Vec3(400.0, 450.0, 100.0);
  request.time_budget_s = 0.05;
  for (int i = 0; i < 24; ++i) {
    for (int j = 1; j < 12; ++j) {
      const double a = 2.0 * M_PI * i / 24, b = M_PI * j / 12;
      request.keep_out.push_back(
          {request.goal +
               20.0 * Vec3(std::sin(b) * std::cos(a), std::sin(b) * std::sin(a), std::cos(b)),
           6.0});
    }
  }
  request.keep_out.push_back({request.goal + Vec3(0, 0, 20), 6.0});
  request.keep_out.push_back({request.goal - Vec3(0, 0, 20), 6.0});
  for (PlannerType type : {PlannerType::kRrtConnect, PlannerType::kRrtStar}) {
    request.planner = type;
    auto result = planner.Plan(request);
    ASSERT_TRUE(result.ok());
    EXPECT_NE(result->outcome, PlanOutcome::kExact) << PlannerTypeName(type);
    EXPECT_LT(result->plan_time_s, request.time_budget_s + 0.03) << PlannerTypeName(type);
  }
  // RRT* with a cost threshold stops early on an open query; without one it
  // spends the whole budget.
  PlanRequest open;
  open.start = Vec3(160.0, 170.0, 100.0);
  open.goal = Vec3(160.0, 230.0, 100.0);
  open.planner = PlannerType::kRrtStar;
  open.time_budget_s = 0.2;
  open.rrtstar_cost_factor = 0.0;
  auto full = planner.Plan(open);
  ASSERT_TRUE(full.ok());
  EXPECT_GT(full->plan_time_s, 0.9 * open.time_budget_s);
  EXPECT_LT(full->plan_time_s, open.time_budget_s + 0.03);
}

}  // namespace
}  // namespace auvhunt::planning

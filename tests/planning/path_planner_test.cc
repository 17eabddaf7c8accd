// The path planner: paths never meet obstacles (checked densely by the
// world's own capsule query), invalid starts and goals are outcomes, bad
// requests are errors, and the iteration, wall-clock and cap budgets hold.
#include "planning/path_planner.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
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
      request.max_iterations = 100000;  // generous: every query here has a path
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
  PlanRequest good;
  good.start = Vec3(300, 450, 100);
  good.goal = Vec3(310, 450, 100);
  ASSERT_TRUE(planner.Plan(good).ok());
  struct Case {
    std::function<void(PlanRequest*)> edit;
    const char* field;
  } cases[] = {
      {[](PlanRequest* r) { r->max_iterations = -1; }, "max_iterations"},
      {[](PlanRequest* r) { r->max_iterations = 1000001; }, "max_iterations"},
      {[](PlanRequest* r) {
         r->budget = PlanBudget::kWallClock;
         r->time_budget_s = 0.0;
       },
       "time_budget_s"},
      {[](PlanRequest* r) {
         r->budget = PlanBudget::kWallClock;
         r->time_budget_s = 11.0;
       },
       "time_budget_s"},
      {[](PlanRequest* r) { r->time_cap_s = -1.0; }, "time_cap_s"},
      {[](PlanRequest* r) { r->time_cap_s = std::nan(""); }, "time_cap_s"},
      {[](PlanRequest* r) { r->rrtstar_cost_factor = 0.5; }, "rrtstar_cost_factor"},
      {[](PlanRequest* r) { r->start.x() = std::nan(""); }, "start"},
      {[](PlanRequest* r) { r->goal.z() = INFINITY; }, "goal"},
  };
  for (const Case& c : cases) {
    PlanRequest request = good;
    c.edit(&request);
    auto result = planner.Plan(request);
    EXPECT_EQ(result.status().code(), absl::StatusCode::kInvalidArgument) << c.field;
    EXPECT_NE(result.status().message().find(c.field), std::string::npos)
        << result.status().message();
  }
  // The unused budget is not checked.
  PlanRequest wall = good;
  wall.budget = PlanBudget::kWallClock;
  wall.max_iterations = -1;
  EXPECT_TRUE(planner.Plan(wall).ok());
}

TEST(PathPlannerTest, ParsesBudgetNames) {
  EXPECT_EQ(*ParsePlanBudget("iterations"), PlanBudget::kIterations);
  EXPECT_EQ(*ParsePlanBudget("wall"), PlanBudget::kWallClock);
  EXPECT_STREQ(PlanBudgetName(PlanBudget::kWallClock), "wall");
  auto bad = ParsePlanBudget("fast");
  EXPECT_EQ(bad.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(bad.status().message().find("budget"), std::string::npos);
}

// An unreachable goal: walled off by a shell of keep-out spheres 20 m round
// it, so the goal itself stays valid.
PlanRequest WalledOffGoal() {
  PlanRequest request;
  request.start = Vec3(60.0, 60.0, 100.0);
  request.goal = Vec3(400.0, 450.0, 100.0);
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
  return request;
}

TEST(PathPlannerTest, StopsAtTheIterationBudget) {
  auto world = Load("training");
  ValidityChecker checker(*world);
  PathPlanner planner(checker);
  PlanRequest request = WalledOffGoal();
  for (PlannerType type : {PlannerType::kRrtConnect, PlannerType::kRrtStar}) {
    for (int budget : {2000, 0}) {  // 0: the planner's default
      request.planner = type;
      request.max_iterations = budget;
      auto result = planner.Plan(request);
      ASSERT_TRUE(result.ok());
      EXPECT_NE(result->outcome, PlanOutcome::kExact) << PlannerTypeName(type);
      // One termination check past the budget says "stop".
      EXPECT_EQ(result->iterations, (budget > 0 ? budget : DefaultPlanIterations(type)) + 1)
          << PlannerTypeName(type) << " " << budget;
    }
  }
  EXPECT_EQ(DefaultPlanIterations(PlannerType::kRrtConnect), kRrtConnectPlanIterations);
  EXPECT_EQ(DefaultPlanIterations(PlannerType::kRrtStar), kRrtStarPlanIterations);
  // RRT* with a cost threshold stops early on an open query; without one it
  // spends the whole budget.
  PlanRequest open;
  open.start = Vec3(160.0, 170.0, 100.0);
  open.goal = Vec3(160.0, 230.0, 100.0);
  open.planner = PlannerType::kRrtStar;
  open.max_iterations = 3000;
  open.rrtstar_cost_factor = 4.0;  // round W1 is about twice the straight line
  auto early = planner.Plan(open);
  ASSERT_TRUE(early.ok());
  EXPECT_EQ(early->outcome, PlanOutcome::kExact);
  EXPECT_LT(early->iterations, open.max_iterations);
  open.rrtstar_cost_factor = 0.0;
  auto full = planner.Plan(open);
  ASSERT_TRUE(full.ok());
  EXPECT_EQ(full->outcome, PlanOutcome::kExact);
  EXPECT_EQ(full->iterations, open.max_iterations + 1);
  EXPECT_LE(full->length, early->length);
}

TEST(PathPlannerTest, SeededPlansRepeatUnderTheIterationBudget) {
  auto world = Load("test-a");
  ValidityChecker checker(*world);
  PathPlanner planner(checker);
  PlanRequest request;
  request.start = Vec3(200.0, 170.0, 90.0);  // hunter A's start, south of W1
  request.goal = Vec3(200.0, 235.0, 90.0);
  request.rrtstar_cost_factor = 0.0;  // RRT* spends the whole budget
  request.max_iterations = 1500;
  for (PlannerType type : {PlannerType::kRrtConnect, PlannerType::kRrtStar}) {
    request.planner = type;
    for (uint32_t seed : {1u, 2u}) {
      request.seed = seed;
      auto first = planner.Plan(request);
      auto second = planner.Plan(request);
      ASSERT_TRUE(first.ok() && second.ok());
      EXPECT_FALSE(first->direct);
      EXPECT_EQ(first->outcome, second->outcome) << PlannerTypeName(type) << " seed " << seed;
      EXPECT_EQ(first->path, second->path) << PlannerTypeName(type) << " seed " << seed;
      EXPECT_EQ(first->iterations, second->iterations);
    }
  }
}

TEST(PathPlannerTest, WallClockBudgetAndCapStopTheSearch) {
  auto world = Load("training");
  ValidityChecker checker(*world);
  PathPlanner planner(checker);
  PlanRequest wall = WalledOffGoal();
  wall.budget = PlanBudget::kWallClock;
  wall.time_budget_s = 0.05;
  // Capped by a tiny wall-clock cap, a huge iteration budget stops long
  // before it is spent.
  PlanRequest capped = WalledOffGoal();
  capped.max_iterations = 1000000;
  capped.time_cap_s = 0.02;
  for (PlannerType type : {PlannerType::kRrtConnect, PlannerType::kRrtStar}) {
    for (PlanRequest* request : {&wall, &capped}) {
      request->planner = type;
      auto result = planner.Plan(*request);
      ASSERT_TRUE(result.ok());
      EXPECT_NE(result->outcome, PlanOutcome::kExact) << PlannerTypeName(type);
      EXPECT_GT(result->iterations, 0);
    }
    EXPECT_LT(planner.Plan(capped)->iterations, capped.max_iterations);
  }
}

}  // namespace
}  // namespace auvhunt::planning

// Collision-free paths for one hunter's position through the 3D volume, with
// OMPL (RRT-Connect by default, RRT* selectable) on the ValidityChecker, the
// budget (a number of planner iterations by default, or wall-clock time) as
// OMPL's termination condition. OMPL types stay in the .cc.
// Thread-safe: every Plan call builds its own OMPL problem.
#ifndef AUVHUNT_PLANNING_PATH_PLANNER_H_
#define AUVHUNT_PLANNING_PATH_PLANNER_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "planning/validity_checker.h"

namespace auvhunt::planning {

enum class PlannerType { kRrtConnect, kRrtStar };

// The default iteration budgets of a plan (PlanRequest::max_iterations = 0):
// about as many iterations as a 10 ms budget allowed each planner on an idle
// machine (docs/planning.md).
inline constexpr int kRrtConnectPlanIterations = 5000;
inline constexpr int kRrtStarPlanIterations = 400;

// "rrtconnect" | "rrtstar"; INVALID_ARGUMENT naming the choices otherwise.
absl::StatusOr<PlannerType> ParsePlannerType(const std::string& name);
const char* PlannerTypeName(PlannerType type);
// kRrtConnectPlanIterations or kRrtStarPlanIterations.
int DefaultPlanIterations(PlannerType type);

// What bounds an OMPL search.
enum class PlanBudget {
  // A number of planner iterations: the same request gives the same plan on
  // any machine and under any load.
  kIterations,
  // Wall-clock time: the plan depends on the machine's speed and load.
  kWallClock,
};

// "iterations" | "wall"; INVALID_ARGUMENT naming the choices otherwise.
absl::StatusOr<PlanBudget> ParsePlanBudget(const std::string& name);
const char* PlanBudgetName(PlanBudget budget);

// How a plan ended: values of a successful call, not errors (OMPL's
// PlannerStatus).
enum class PlanOutcome {
  kExact,         // the path reaches the goal
  kApproximate,   // the path ends at the reachable state nearest the goal
  kTimeout,       // nothing useful within the budget (empty path)
  kInvalidStart,  // the start is not valid (empty path)
  kInvalidGoal,   // the goal is not valid (empty path)
};
const char* PlanOutcomeName(PlanOutcome outcome);

struct PlanRequest {
  Vec3 start = Vec3::Zero();
  Vec3 goal = Vec3::Zero();
  PlannerType planner = PlannerType::kRrtConnect;
  PlanBudget budget = PlanBudget::kIterations;
  // kIterations: OMPL stops after this many planner iterations (termination
  // checks, one per sample and extension), in [0, 1000000]; 0 = the
  // planner's default (DefaultPlanIterations).
  int max_iterations = 0;
  // kWallClock: OMPL stops after this much wall time (s), in (0, 10].
  double time_budget_s = 0.01;
  // A wall-clock cap on either budget (s), e.g. what is left of an RPC
  // deadline: 0 = none, else in (0, 10]. A plan it stops may not repeat.
  double time_cap_s = 0.0;
  // RRT* only: stop as soon as the path is no longer than this factor times
  // the straight-line distance (>= 1); 0 = spend the whole budget improving.
  double rrtstar_cost_factor = 1.1;
  // Try the straight motion first and return it when valid (no OMPL call).
  bool try_direct = true;
  // Shorten the OMPL path by greedy shortcutting (deterministic, no budget).
  bool simplify = true;
  // Seeds OMPL's samplers so a plan repeats (under an iteration budget
  // always; under a wall-clock budget or cap only when it was not reached).
  uint32_t seed = 1;
  // Spheres the path stays out of (start and goal included).
  std::vector<KeepOut> keep_out;
};

struct PlanResult {
  PlanOutcome outcome = PlanOutcome::kTimeout;
  std::vector<Vec3> path;    // start … goal (or nearest state), empty on failure
  double length = 0.0;       // m, along the path
  double plan_time_s = 0.0;  // wall time of the call
  bool direct = false;       // the straight motion was valid (no OMPL search)
  int64_t iterations = 0;    // planner iterations of the OMPL search (0 without one)
};

class PathPlanner {
 public:
  // `checker` must outlive the planner. Silences OMPL's console (its
  // warnings and errors go to stderr prefixed "ompl:", the rest is dropped).
  explicit PathPlanner(const ValidityChecker& checker);

  // INVALID_ARGUMENT naming the field for non-finite points, an iteration
  // budget outside [0, 1000000], a time budget outside (0, 10] s, a cap
  // neither 0 nor in (0, 10] s, or a cost factor in (0, 1); INTERNAL carrying
  // start, goal and seed when OMPL throws. Invalid start or goal and failures
  // to find a path are outcomes.
  absl::StatusOr<PlanResult> Plan(const PlanRequest& request) const;

  const ValidityChecker& checker() const { return checker_; }

 private:
  const ValidityChecker& checker_;
};

// Length (m) of a polyline.
double PathLength(const std::vector<Vec3>& path);

}  // namespace auvhunt::planning

#endif  // AUVHUNT_PLANNING_PATH_PLANNER_H_

// Collision-free paths for one hunter's position through the 3D volume, with
// OMPL (RRT-Connect by default, RRT* selectable) on the ValidityChecker, the
// time budget as OMPL's termination condition. OMPL types stay in the .cc.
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

// "rrtconnect" | "rrtstar"; INVALID_ARGUMENT naming the choices otherwise.
absl::StatusOr<PlannerType> ParsePlannerType(const std::string& name);
const char* PlannerTypeName(PlannerType type);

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
  // Wall-clock budget (s), in (0, 10]; OMPL stops at it. Simplification
  // gets what is left of it.
  double time_budget_s = 0.01;
  // RRT* only: stop as soon as the path is no longer than this factor times
  // the straight-line distance (>= 1); 0 = spend the whole budget improving.
  double rrtstar_cost_factor = 1.1;
  // Try the straight motion first and return it when valid (no OMPL call).
  bool try_direct = true;
  // Shorten the OMPL path by greedy shortcutting (deterministic).
  bool simplify = true;
  // Seeds OMPL's samplers so a plan repeats (given the same budget outcome).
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
};

class PathPlanner {
 public:
  // `checker` must outlive the planner. Silences OMPL's console (its
  // warnings and errors go to stderr prefixed "ompl:", the rest is dropped).
  explicit PathPlanner(const ValidityChecker& checker);

  // INVALID_ARGUMENT for non-finite points, a budget outside (0, 10] s or a
  // cost factor in (0, 1); INTERNAL carrying start, goal and seed when OMPL
  // throws. Invalid start or goal and failures to find a path are outcomes.
  absl::StatusOr<PlanResult> Plan(const PlanRequest& request) const;

  const ValidityChecker& checker() const { return checker_; }

 private:
  const ValidityChecker& checker_;
};

// Length (m) of a polyline.
double PathLength(const std::vector<Vec3>& path);

}  // namespace auvhunt::planning

#endif  // AUVHUNT_PLANNING_PATH_PLANNER_H_

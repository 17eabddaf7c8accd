#include "planning/path_planner.h"

#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/terminationconditions/IterationTerminationCondition.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/Console.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <memory>
#include <mutex>

#include "absl/strings/str_format.h"
#include "common/status_macros.h"

namespace auvhunt::planning {
namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;

// OMPL logs at info/debug level to stdout by default; errors go to stderr
// with a prefix, everything else is dropped.
class OmplToStderr : public ompl::msg::OutputHandler {
 public:
  void log(const std::string& text, ompl::msg::LogLevel level, const char*, int) override {
    if (level >= ompl::msg::LOG_ERROR) std::fprintf(stderr, "ompl: %s\n", text.c_str());
  }
};

void SilenceOmpl() {
  static std::once_flag once;
  std::call_once(once, [] {
    static OmplToStderr handler;
    ompl::msg::useOutputHandler(&handler);
    ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
  });
}

// Samplers and planners seeded per request, so plans repeat.
class SeededSampler : public ob::RealVectorStateSampler {
 public:
  SeededSampler(const ob::StateSpace* space, uint32_t seed) : ob::RealVectorStateSampler(space) {
    rng_.setLocalSeed(seed);
  }
};
class SeededRrtConnect : public og::RRTConnect {
 public:
  SeededRrtConnect(const ob::SpaceInformationPtr& si, uint32_t seed) : og::RRTConnect(si) {
    rng_.setLocalSeed(seed);
  }
};
class SeededRrtStar : public og::RRTstar {
 public:
  SeededRrtStar(const ob::SpaceInformationPtr& si, uint32_t seed) : og::RRTstar(si) {
    rng_.setLocalSeed(seed);
  }
};

class Validity : public ob::StateValidityChecker {
 public:
  Validity(const ob::SpaceInformationPtr& si, const ValidityChecker& checker,
           const std::vector<KeepOut>* keep_out)
      : ob::StateValidityChecker(si), checker_(checker), keep_out_(keep_out) {}
  bool isValid(const ob::State* state) const override {
    const auto* s = state->as<ob::RealVectorStateSpace::StateType>();
    return checker_.IsValid(Vec3(s->values[0], s->values[1], s->values[2]), keep_out_);
  }

 private:
  const ValidityChecker& checker_;
  const std::vector<KeepOut>* keep_out_;
};

bool Finite(const Vec3& v) { return v.allFinite(); }

// Greedy string pulling: from each kept vertex, jump to the farthest later
// vertex in straight sight. Deterministic (OMPL's simplifier draws from an
// unseeded generator and runs against the clock).
std::vector<Vec3> Shortcut(const ValidityChecker& checker, const std::vector<Vec3>& path,
                           const std::vector<KeepOut>* keep_out) {
  if (path.size() <= 2) return path;
  std::vector<Vec3> out = {path.front()};
  size_t i = 0;
  while (i + 1 < path.size()) {
    size_t j = path.size() - 1;
    while (j > i + 1 && !checker.MotionValid(path[i], path[j], keep_out)) --j;
    out.push_back(path[j]);
    i = j;
  }
  return out;
}

// INVALID_ARGUMENT naming the first field of `request` out of its range.
absl::Status ValidateRequest(const PlanRequest& request) {
  if (!Finite(request.start)) return absl::InvalidArgumentError("start: must be finite");
  if (!Finite(request.goal)) return absl::InvalidArgumentError("goal: must be finite");
  if (request.budget == PlanBudget::kIterations &&
      !(request.max_iterations >= 0 && request.max_iterations <= 1000000)) {
    return absl::InvalidArgumentError("max_iterations: must be in [0, 1000000] (0 = default)");
  }
  if (request.budget == PlanBudget::kWallClock &&
      !(request.time_budget_s > 0.0 && request.time_budget_s <= 10.0)) {
    return absl::InvalidArgumentError("time_budget_s: must be in (0, 10] s");
  }
  if (!(request.time_cap_s == 0.0 || (request.time_cap_s > 0.0 && request.time_cap_s <= 10.0))) {
    return absl::InvalidArgumentError("time_cap_s: must be 0 or in (0, 10] s");
  }
  if (!(request.rrtstar_cost_factor == 0.0 || request.rrtstar_cost_factor >= 1.0)) {
    return absl::InvalidArgumentError("rrtstar_cost_factor: must be 0 or >= 1");
  }
  return absl::OkStatus();
}

// The request's budget as OMPL's termination condition, counting the checks
// (one per planner iteration) in `*checks`. `iterations` must outlive the
// returned condition.
ob::PlannerTerminationCondition Budget(const PlanRequest& request,
                                       ob::IterationTerminationCondition* iterations,
                                       int64_t* checks) {
  ob::PlannerTerminationCondition budget =
      request.budget == PlanBudget::kIterations
          ? ob::PlannerTerminationCondition(*iterations)
          : ob::timedPlannerTerminationCondition(request.time_budget_s);
  if (request.time_cap_s > 0.0) {
    budget = ob::plannerOrTerminationCondition(
        budget, ob::timedPlannerTerminationCondition(request.time_cap_s));
  }
  return ob::PlannerTerminationCondition([budget, checks] {
    ++*checks;
    return budget();
  });
}

// OMPL's status as an outcome; false for statuses that are failures.
bool OutcomeOf(ob::PlannerStatus status, PlanOutcome* outcome) {
  switch (ob::PlannerStatus::StatusType(status)) {
    case ob::PlannerStatus::EXACT_SOLUTION:
      *outcome = PlanOutcome::kExact;
      return true;
    case ob::PlannerStatus::APPROXIMATE_SOLUTION:
      *outcome = PlanOutcome::kApproximate;
      return true;
    case ob::PlannerStatus::TIMEOUT:
      *outcome = PlanOutcome::kTimeout;
      return true;
    case ob::PlannerStatus::INVALID_START:
      *outcome = PlanOutcome::kInvalidStart;
      return true;
    case ob::PlannerStatus::INVALID_GOAL:
      *outcome = PlanOutcome::kInvalidGoal;
      return true;
    default:
      return false;
  }
}

// Start, goal and seed of a request, for error messages.
std::string Describe(const PlanRequest& request) {
  return absl::StrFormat("from (%g, %g, %g) to (%g, %g, %g), seed %u", request.start.x(),
                         request.start.y(), request.start.z(), request.goal.x(), request.goal.y(),
                         request.goal.z(), request.seed);
}

// The OMPL problem of `request` on `checker`, built and solved under the
// request's budget; fills the outcome, the (unsimplified) path and the
// iteration count. INTERNAL naming start, goal and seed when OMPL fails or
// throws.
absl::Status Search(const ValidityChecker& checker, const PlanRequest& request,
                    PlanResult* result) {
  try {
    const geometry::Box& volume = checker.world().volume();
    auto space = std::make_shared<ob::RealVectorStateSpace>(3);
    ob::RealVectorBounds bounds(3);
    for (int a = 0; a < 3; ++a) {
      bounds.setLow(a, volume.min[a]);
      bounds.setHigh(a, volume.max[a]);
    }
    space->setBounds(bounds);
    auto sampler_count = std::make_shared<uint32_t>(0);
    const uint32_t seed = request.seed;
    space->setStateSamplerAllocator([sampler_count, seed](const ob::StateSpace* s) {
      return std::make_shared<SeededSampler>(s, seed * 7919u + (*sampler_count)++);
    });
    og::SimpleSetup setup(space);
    const ob::SpaceInformationPtr& si = setup.getSpaceInformation();
    setup.setStateValidityChecker(std::make_shared<Validity>(si, checker, &request.keep_out));
    si->setStateValidityCheckingResolution(checker.config().motion_resolution_m /
                                           space->getMaximumExtent());
    ob::ScopedState<ob::RealVectorStateSpace> start(space), goal(space);
    for (int a = 0; a < 3; ++a) {
      start[a] = request.start[a];
      goal[a] = request.goal[a];
    }
    setup.setStartAndGoalStates(start, goal, 0.5);
    if (request.planner == PlannerType::kRrtStar) {
      auto objective = std::make_shared<ob::PathLengthOptimizationObjective>(si);
      const double straight = (request.goal - request.start).norm();
      objective->setCostThreshold(ob::Cost(request.rrtstar_cost_factor * straight));
      setup.setOptimizationObjective(objective);
      setup.setPlanner(std::make_shared<SeededRrtStar>(si, seed));
    } else {
      setup.setPlanner(std::make_shared<SeededRrtConnect>(si, seed));
    }
    ob::IterationTerminationCondition iterations(
        static_cast<unsigned>(request.max_iterations > 0 ? request.max_iterations
                                                         : DefaultPlanIterations(request.planner)));
    const ob::PlannerStatus status = setup.solve(Budget(request, &iterations, &result->iterations));
    if (!OutcomeOf(status, &result->outcome)) {
      return absl::InternalError(absl::StrFormat("OMPL %s failed (%s) %s",
                                                 PlannerTypeName(request.planner),
                                                 status.asString(), Describe(request)));
    }
    if (result->outcome == PlanOutcome::kExact || result->outcome == PlanOutcome::kApproximate) {
      for (const ob::State* s : setup.getSolutionPath().getStates()) {
        const auto* v = s->as<ob::RealVectorStateSpace::StateType>();
        result->path.emplace_back(v->values[0], v->values[1], v->values[2]);
      }
    }
  } catch (const std::exception& e) {
    return absl::InternalError(absl::StrFormat(
        "OMPL %s threw %s: %s", PlannerTypeName(request.planner), Describe(request), e.what()));
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<PlannerType> ParsePlannerType(const std::string& name) {
  if (name == "rrtconnect") return PlannerType::kRrtConnect;
  if (name == "rrtstar") return PlannerType::kRrtStar;
  return absl::InvalidArgumentError(
      absl::StrFormat("planner: unknown \"%s\" (rrtconnect, rrtstar)", name));
}

const char* PlannerTypeName(PlannerType type) {
  return type == PlannerType::kRrtStar ? "rrtstar" : "rrtconnect";
}

int DefaultPlanIterations(PlannerType type) {
  return type == PlannerType::kRrtStar ? kRrtStarPlanIterations : kRrtConnectPlanIterations;
}

absl::StatusOr<PlanBudget> ParsePlanBudget(const std::string& name) {
  if (name == "iterations") return PlanBudget::kIterations;
  if (name == "wall") return PlanBudget::kWallClock;
  return absl::InvalidArgumentError(
      absl::StrFormat("budget: unknown \"%s\" (iterations, wall)", name));
}

const char* PlanBudgetName(PlanBudget budget) {
  return budget == PlanBudget::kWallClock ? "wall" : "iterations";
}

const char* PlanOutcomeName(PlanOutcome outcome) {
  switch (outcome) {
    case PlanOutcome::kExact:
      return "exact";
    case PlanOutcome::kApproximate:
      return "approximate";
    case PlanOutcome::kTimeout:
      return "timeout";
    case PlanOutcome::kInvalidStart:
      return "invalid_start";
    case PlanOutcome::kInvalidGoal:
      return "invalid_goal";
  }
  return "unknown";
}

double PathLength(const std::vector<Vec3>& path) {
  double length = 0.0;
  for (size_t i = 1; i < path.size(); ++i) length += (path[i] - path[i - 1]).norm();
  return length;
}

PathPlanner::PathPlanner(const ValidityChecker& checker) : checker_(checker) { SilenceOmpl(); }

absl::StatusOr<PlanResult> PathPlanner::Plan(const PlanRequest& request) const {
  RETURN_IF_ERROR(ValidateRequest(request));
  const auto t0 = std::chrono::steady_clock::now();
  PlanResult result;
  const std::vector<KeepOut>* keep_out = &request.keep_out;
  if (!checker_.IsValid(request.start, keep_out)) {
    result.outcome = PlanOutcome::kInvalidStart;
  } else if (!checker_.IsValid(request.goal, keep_out)) {
    result.outcome = PlanOutcome::kInvalidGoal;
  } else if (request.try_direct && checker_.MotionValid(request.start, request.goal, keep_out)) {
    result.outcome = PlanOutcome::kExact;
    result.path = {request.start, request.goal};
    result.direct = true;
  } else {
    RETURN_IF_ERROR(Search(checker_, request, &result));
    if (request.simplify) result.path = Shortcut(checker_, result.path, keep_out);
  }
  result.length = PathLength(result.path);
  result.plan_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace auvhunt::planning

#include "planning/path_planner.h"

#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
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
  if (!Finite(request.start)) return absl::InvalidArgumentError("start: must be finite");
  if (!Finite(request.goal)) return absl::InvalidArgumentError("goal: must be finite");
  if (!(request.time_budget_s > 0.0 && request.time_budget_s <= 10.0)) {
    return absl::InvalidArgumentError("time_budget_s: must be in (0, 10] s");
  }
  if (!(request.rrtstar_cost_factor == 0.0 || request.rrtstar_cost_factor >= 1.0)) {
    return absl::InvalidArgumentError("rrtstar_cost_factor: must be 0 or >= 1");
  }
  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&]() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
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
  }
  if (result.outcome != PlanOutcome::kTimeout || result.direct) {
    result.length = PathLength(result.path);
    result.plan_time_s = elapsed();
    return result;
  }

  try {
    const geometry::Box& volume = checker_.world().volume();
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
    setup.setStateValidityChecker(std::make_shared<Validity>(si, checker_, keep_out));
    si->setStateValidityCheckingResolution(checker_.config().motion_resolution_m /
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
    const ob::PlannerStatus status =
        setup.solve(ob::timedPlannerTerminationCondition(request.time_budget_s));
    switch (ob::PlannerStatus::StatusType(status)) {
      case ob::PlannerStatus::EXACT_SOLUTION:
        result.outcome = PlanOutcome::kExact;
        break;
      case ob::PlannerStatus::APPROXIMATE_SOLUTION:
        result.outcome = PlanOutcome::kApproximate;
        break;
      case ob::PlannerStatus::TIMEOUT:
        result.outcome = PlanOutcome::kTimeout;
        break;
      case ob::PlannerStatus::INVALID_START:
        result.outcome = PlanOutcome::kInvalidStart;
        break;
      case ob::PlannerStatus::INVALID_GOAL:
        result.outcome = PlanOutcome::kInvalidGoal;
        break;
      default:
        return absl::InternalError(
            absl::StrFormat("OMPL %s failed (%s) from (%g, %g, %g) to (%g, %g, %g), seed %u",
                            PlannerTypeName(request.planner), status.asString(), request.start.x(),
                            request.start.y(), request.start.z(), request.goal.x(),
                            request.goal.y(), request.goal.z(), seed));
    }
    if (result.outcome == PlanOutcome::kExact || result.outcome == PlanOutcome::kApproximate) {
      og::PathGeometric& path = setup.getSolutionPath();
      for (const ob::State* s : path.getStates()) {
        const auto* v = s->as<ob::RealVectorStateSpace::StateType>();
        result.path.emplace_back(v->values[0], v->values[1], v->values[2]);
      }
      if (request.simplify) result.path = Shortcut(checker_, result.path, keep_out);
    }
  } catch (const std::exception& e) {
    return absl::InternalError(absl::StrFormat(
        "OMPL %s threw from (%g, %g, %g) to (%g, %g, %g), seed %u: %s",
        PlannerTypeName(request.planner), request.start.x(), request.start.y(), request.start.z(),
        request.goal.x(), request.goal.y(), request.goal.z(), request.seed, e.what()));
  }
  result.length = PathLength(result.path);
  result.plan_time_s = elapsed();
  return result;
}

}  // namespace auvhunt::planning

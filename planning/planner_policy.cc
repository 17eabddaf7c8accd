#include "planning/planner_policy.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "common/angles.h"
#include "sim/policy_names.h"
#include "sim/pursuit.h"

namespace auvhunt::planning {
namespace {

using sim::Flat;

// Closest point to `p` on segment a–b, as a fraction of the segment.
double ProjectOnSegment(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double len2 = ab.squaredNorm();
  return len2 > 1e-12 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
}

}  // namespace

bool IsPlannerVariant(const std::string& name) {
  const std::string canonical = sim::CanonicalPolicyName(name);
  return canonical == "ompl-v1" || canonical == "ompl-v2";
}

absl::StatusOr<PlannerPolicyConfig> PlannerVariant(const std::string& name,
                                                   PlannerPolicyConfig base) {
  if (!IsPlannerVariant(name)) {
    return absl::InvalidArgumentError(
        absl::StrCat("--policy: unknown planner hunters \"", name, "\" (ompl-v2, ompl-v1)"));
  }
  if (sim::CanonicalPolicyName(name) == "ompl-v2") base.pursuit = sim::WithV2Closing(base.pursuit);
  return base;
}

struct PlannerPolicy::HunterMemory {
  sim::MotionTracker motion;  // the evader's velocity and the current, from its own history
  int steps = 0;              // observations so far in the episode
  double progress = 0.0;      // this hunter's view of how far the ring has closed
  std::vector<Vec3> path;     // the path being followed (empty = none)
  size_t segment = 0;         // the path segment the hunter is on
  Vec3 path_goal = Vec3::Zero();
  int since_plan = 0;  // steps since the last plan
  int guard_side = 0;  // +1 / −1: the side the guard last turned to
};

struct PlannerPolicy::MapTools {
  MapTools(const geometry::World& world, const PlannerPolicyConfig& config)
      : checker(world, config.validity),
        guard(world,
              [&] {
                ValidityConfig g = config.validity;
                g.clearance_m = config.guard_clearance_m;
                g.wall_margin_m = std::min(g.wall_margin_m, 2.0);
                g.depth_margin_m = std::min(g.depth_margin_m, 1.0);
                return g;
              }()),
        planner(checker) {}
  ValidityChecker checker;
  ValidityChecker guard;  // the narrower last guard on every command
  PathPlanner planner;
};

PlannerPolicy::PlannerPolicy(const sim::EnvSpec& spec, const geometry::World& world,
                             const PlannerPolicyConfig& config)
    : PlannerPolicy(spec, std::vector<const geometry::World*>{&world}, 0, config) {}

PlannerPolicy::PlannerPolicy(const sim::EnvSpec& spec, std::vector<const geometry::World*> worlds,
                             int64_t layout_offset, const PlannerPolicyConfig& config)
    : spec_(spec),
      volume_(spec.volume),
      vehicle_(spec.episode.vehicle),
      config_(config),
      codec_(spec),
      pursuit_(config.pursuit, spec),
      worlds_(std::move(worlds)),
      layout_offset_(layout_offset),
      tools_(worlds_.size()) {}

PlannerPolicy::MapTools& PlannerPolicy::ToolsFor(int64_t episode) {
  const int64_t n = static_cast<int64_t>(worlds_.size());
  const size_t k = static_cast<size_t>(((episode + layout_offset_) % n + n) % n);
  if (tools_[k] == nullptr) tools_[k] = std::make_unique<MapTools>(*worlds_[k], config_);
  return *tools_[k];
}

PlannerPolicy::~PlannerPolicy() = default;

Vec3 PlannerPolicy::FollowPath(const View& view, HunterMemory* memory) const {
  const std::vector<Vec3>& path = memory->path;
  // Advance along the path to the segment nearest the hunter.
  size_t best = memory->segment;
  double best_d = 1e300, best_t = 0.0;
  for (size_t i = memory->segment; i + 1 < path.size(); ++i) {
    const double t = ProjectOnSegment(view.self, path[i], path[i + 1]);
    const double d = (path[i] + t * (path[i + 1] - path[i]) - view.self).norm();
    if (d < best_d) {
      best_d = d;
      best = i;
      best_t = t;
    }
  }
  memory->segment = best;
  // Walk `lookahead` metres on from the projection.
  double left = config_.lookahead_m;
  Vec3 point = path[best] + best_t * (path[best + 1] - path[best]);
  for (size_t i = best; i + 1 < path.size() && left > 0.0; ++i) {
    const Vec3 next = path[i + 1];
    const double d = (next - point).norm();
    if (d >= left) {
      point += left / d * (next - point);
      left = 0.0;
    } else {
      point = next;
      left -= d;
    }
  }
  // Coordinated horizontal and vertical speed so both arrive together.
  const Vec3 d = point - view.self;
  const double th = std::hypot(d.x(), d.y()) / vehicle_.u_max;
  const double tv = std::abs(d.z()) / vehicle_.w_max;
  const double t = std::max({th, tv, 1.0});
  return d / t;
}

Vec3 PlannerPolicy::Guard(const View& view, const Vec3& desired, int* side) const {
  const double speed = std::hypot(desired.x(), desired.y());
  if (!map_->guard.IsFree(view.self)) {
    // Too near already: drop the part of the command towards the nearest
    // box and back away from it.
    const geometry::Box* nearest = nullptr;
    double best = 1e300;
    for (const auto& b : map_->guard.boxes()) {
      const double d = b.Distance(view.self);
      if (d < best) {
        best = d;
        nearest = &b;
      }
    }
    if (nearest == nullptr || best > map_->guard.inflation_m()) return desired;
    const Vec3 closest = view.self.cwiseMax(nearest->min).cwiseMin(nearest->max);
    const Vec3 away = Flat(view.self - closest);
    if (away.norm() < 1e-6) return desired;
    const Vec3 n = away.normalized();
    Vec3 out = desired - std::min(0.0, desired.dot(n)) * n;
    return out + 0.5 * vehicle_.u_max * n;
  }
  const double run = config_.guard_horizon_s * std::max(speed, 1.0);
  const double dz = config_.guard_horizon_s * desired.z();
  auto clear = [&](double angle) {
    const Vec3 end = view.self + Vec3(run * std::cos(angle), run * std::sin(angle), dz);
    return map_->guard.MotionValid(view.self, end);
  };
  const double base = std::atan2(desired.y(), desired.x());
  if (clear(base)) {
    *side = 0;
    return desired;
  }
  // Least turn that clears, on the side taken last time first (no dithering).
  const int first = *side != 0 ? *side : 1;
  for (int k = 1; k <= 18; ++k) {
    for (int s : {first, -first}) {
      const double angle = base + s * k * DegToRad(10.0);
      if (clear(angle)) {
        *side = s;
        const double v = std::max(speed, 0.5);
        return Vec3(v * std::cos(angle), v * std::sin(angle), desired.z());
      }
    }
  }
  return Vec3(0.0, 0.0, desired.z());
}

Vec3 PlannerPolicy::NearestFree(const Vec3& p, const std::vector<KeepOut>& keep_out) const {
  if (map_->checker.IsValid(p, &keep_out)) return p;
  // Rings of candidates at growing horizontal distances, then above/below.
  for (double r = 4.0; r <= 60.0; r += 4.0) {
    for (int k = 0; k < 16; ++k) {
      const double a = 2.0 * kPi * k / 16;
      const Vec3 c = p + r * Vec3(std::cos(a), std::sin(a), 0.0);
      if (map_->checker.IsValid(c, &keep_out)) return c;
    }
  }
  return p;
}

void PlannerPolicy::Replan(const View& view, const Vec3& goal, std::vector<KeepOut> keep_out,
                           uint32_t seed, HunterMemory* memory) {
  PlanRequest request;
  // A hunter inside the inflation (passing an obstacle closely, pushed by a
  // mate) plans from the nearest free point and heads there first.
  request.start = NearestFree(view.self, {});
  request.planner = config_.planner;
  request.budget = config_.plan_budget;
  request.max_iterations = config_.plan_iterations;
  request.time_budget_s = config_.plan_budget_s;
  request.rrtstar_cost_factor = config_.rrtstar_cost_factor;
  request.seed = seed;
  // Keep-out spheres holding the start or the goal would make the problem
  // unsolvable; they are dropped.
  const Vec3 target = NearestFree(goal, {});
  keep_out.erase(std::remove_if(keep_out.begin(), keep_out.end(),
                                [&](const KeepOut& k) {
                                  return (view.self - k.centre).norm() < k.radius ||
                                         (target - k.centre).norm() < k.radius;
                                }),
                 keep_out.end());
  request.goal = NearestFree(target, keep_out);
  request.keep_out = std::move(keep_out);
  memory->path.clear();
  memory->segment = 0;
  memory->since_plan = 0;
  memory->path_goal = goal;
  auto result = map_->planner.Plan(request);
  ++stats_.plans;
  if (!result.ok()) {
    ++stats_.errors;
    return;
  }
  stats_.plan_time_s += result->plan_time_s;
  stats_.max_plan_time_s = std::max(stats_.max_plan_time_s, result->plan_time_s);
  if (!result->direct) {
    ++stats_.ompl_plans;
    stats_.ompl_time_s += result->plan_time_s;
    stats_.ompl_iterations += result->iterations;
    stats_.max_plan_iterations = std::max(stats_.max_plan_iterations, result->iterations);
  }
  ++stats_.outcomes[static_cast<int>(result->outcome)];
  if (result->path.size() >= 2) {
    memory->path = std::move(result->path);
    if (memory->path.front() != view.self) memory->path.insert(memory->path.begin(), view.self);
  }
}

Vec3 PlannerPolicy::Approach(const View& view, const sim::RingTeam& team, const Vec3& slot,
                             double holdoff, int64_t episode, int hunter, HunterMemory* memory) {
  const sim::RingPursuitConfig& ring = config_.pursuit;
  const Vec3& e = view.evader;
  const Vec3& ve = memory->motion.evader_velocity;
  const double progress = memory->progress;
  // The slot round where the evader will be when the hunter gets there.
  const double off = (slot - view.self).norm();
  const double tau = std::min(config_.prediction_horizon_s, off / vehicle_.u_max);
  Vec3 predicted = e + tau * ve;
  for (int a = 0; a < 3; ++a)
    predicted[a] = std::clamp(predicted[a], volume_.min[a], volume_.max[a]);
  const Vec3 centre = pursuit_.Centre(predicted, progress);
  const Vec3 goal = pursuit_.ShapeSlot(
      view, team, hunter, centre, progress,
      pursuit_.Slot(team, centre, team.my_rank, team.my_layer, progress, ring.gather_layer_m));
  const double reach = ring.evader_perception_m + ring.holdoff_margin_m;
  std::vector<KeepOut> keep_out;
  if (progress == 0.0) keep_out = {{e, reach}, {predicted, reach}};
  ++memory->since_plan;
  bool replan = memory->path.empty() || memory->since_plan >= config_.replan_period ||
                (goal - memory->path_goal).norm() > config_.goal_moved_m;
  if (!replan) {
    const size_t next = std::min(memory->segment + 1, memory->path.size() - 1);
    replan = !map_->checker.MotionValid(view.self, memory->path[next]);
  }
  if (replan) {
    const uint32_t seed = static_cast<uint32_t>(episode * 1000003 + hunter * 7919 + memory->steps);
    Replan(view, goal, std::move(keep_out), seed, memory);
  }
  if (!memory->path.empty()) return FollowPath(view, memory);
  return pursuit_.TrackSlot(view, ve, slot, holdoff);
}

void PlannerPolicy::ActHunter(const View& view, int64_t episode, int hunter, HunterMemory* memory,
                              float* action) {
  memory->motion.Update(view, config_.drift_smoothing);
  ++memory->steps;
  if (map_->checker.world().has_moving_obstacles()) {
    // Moving obstacles as they are now (the observation of step steps − 1).
    const double now = (memory->steps - 1) * spec_.episode.dt;
    map_->checker.SetObstacleTime(now);
    map_->guard.SetObstacleTime(now);
  }
  // Slots in bearing order around the evader, the ring turned to fit the
  // team; the shallower half of the team above, the deeper half below.
  const sim::RingTeam team = pursuit_.Arrange(view);
  double& progress = memory->progress;
  progress =
      pursuit_.StepProgress(progress, pursuit_.MeasureOffSlots(team, view.evader, progress).worst);
  const Vec3 centre = pursuit_.Centre(view.evader, progress);
  const Vec3 slot = pursuit_.ShapeSlot(view, team, hunter, centre, progress,
                                       pursuit_.Slot(team, centre, team.my_rank, team.my_layer,
                                                     progress, config_.pursuit.gather_layer_m));
  const double holdoff = pursuit_.Holdoff(view, progress, slot);

  Vec3 desired;
  if ((slot - view.self).norm() < config_.track_distance_m &&
      map_->checker.MotionValid(view.self, slot)) {
    memory->path.clear();
    desired = pursuit_.TrackSlot(view, memory->motion.evader_velocity, slot, holdoff);
  } else {
    desired = Approach(view, team, slot, holdoff, episode, hunter, memory);
  }
  desired = Guard(view, pursuit_.AddPushes(view, desired), &memory->guard_side);
  desired -= memory->motion.drift;  // the command is relative to the water
  pursuit_.ToAction(view, desired, action);
}

void PlannerPolicy::Act(const sim::BatchStep& step, std::vector<float>* actions) {
  const int n = static_cast<int>(step.episode.size());
  const int h = spec_.num_hunters;
  const int d = spec_.observation_size();
  actions->assign(static_cast<size_t>(n) * h * 3, 0.0f);
  episode_.resize(n, -1);
  memory_.resize(static_cast<size_t>(n) * h);
  for (int k = 0; k < n; ++k) {
    if (episode_[k] != step.episode[k]) {
      episode_[k] = step.episode[k];
      std::fill_n(memory_.begin() + static_cast<size_t>(k) * h, h, HunterMemory{});
    }
    const float* env_obs = step.observation.data() + static_cast<size_t>(k) * h * d;
    map_ = &ToolsFor(step.episode[k]);
    for (int i = 0; i < h; ++i) {
      const size_t slot = static_cast<size_t>(k) * h + i;
      ActHunter(codec_.Decode(env_obs + i * d), step.episode[k], i, &memory_[slot],
                actions->data() + slot * 3);
    }
  }
}

}  // namespace auvhunt::planning

// The classical baseline (docs/planning.md): planner hunters. Each hunter takes
// a slot on an encirclement ring around the evader (slots assigned in bearing
// order, so paths do not cross; the shallower half of the team a layer above
// the evader, the deeper half a layer below, beyond its perception while the
// team gathers, closing in together once every hunter holds its slot — the ring
// of sim/ring_pursuit.h, shared with ScriptedPolicy). Far from its slot, or
// with an obstacle in the way, a hunter plans a path with OMPL to the slot
// around the evader's predicted position, keeping out of the evader's
// perception while gathering, and follows it by steering at a lookahead
// point; it replans at a fixed period, when the goal has moved, or when the
// way ahead is no longer valid. Near its slot with a clear line it tracks the
// slot directly. The commands go through the same (Δu, Δw, Δψ) limits as
// every learner.
// It reads only the observation a learner gets (its own state, the evader's
// position, delayed collaborators, sonar) and its memory of earlier
// observations, plus the static map (the world's geometry, like a chart).
#ifndef AUVHUNT_PLANNING_PLANNER_POLICY_H_
#define AUVHUNT_PLANNING_PLANNER_POLICY_H_

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "planning/path_planner.h"
#include "planning/validity_checker.h"
#include "sim/env_config.h"
#include "sim/observation_codec.h"
#include "sim/policy.h"
#include "sim/ring_pursuit.h"

namespace auvhunt::planning {

struct PlannerPolicyConfig {
  // The ring (slots, layers, closing), the safety pushes and the turn
  // slowdown: the scripted hunters' values but for those set here.
  sim::RingPursuitConfig pursuit = [] {
    sim::RingPursuitConfig c;
    c.slot_wall_margin_m = 15.0;
    c.slot_depth_margin_m = 6.0;
    c.avoid_range_m = 5.0;
    c.sidestep_gain = 0.0;
    c.face_margin_m = 8.0;
    c.face_depth_margin_m = 3.0;
    c.face_lookahead_s = 4.0;
    c.reverse_speed_factor = 0.3;
    c.ease_turns = true;
    return c;
  }();
  double drift_smoothing = 0.2;  // weight of the newest sample in the current estimate
  // Planning.
  PlannerType planner = PlannerType::kRrtConnect;
  // What bounds each plan: planner iterations (the default; a seeded run
  // repeats on any machine and under any load) or wall-clock time.
  PlanBudget plan_budget = PlanBudget::kIterations;
  int plan_iterations = 0;             // per plan, [0, 1000000]; 0 = the planner's default
  double plan_budget_s = 0.01;         // per plan with kWallClock, (0, 10]
  double rrtstar_cost_factor = 1.1;    // see PlanRequest
  int replan_period = 10;              // steps between plans while following a path
  double goal_moved_m = 10.0;          // replan sooner when the goal moved this far
  double lookahead_m = 8.0;            // the path point steered at, ahead of the hunter
  double track_distance_m = 15.0;      // nearer than this to a clear slot: track it directly
  double prediction_horizon_s = 30.0;  // longest look ahead at the evader's motion
  ValidityConfig validity;
  // The last guard on every command: the run ahead over this many seconds
  // must keep the capsule this clear of obstacles (a narrower inflation than
  // planning uses), else the command turns by the least angle that is.
  double guard_horizon_s = 8.0;
  double guard_clearance_m = 2.0;
};

// The named planner hunters (an earlier name, sim/policy_names.h, is read as
// the name it maps to) on `base`: "ompl-v1" (earlier "ompl") keeps `base`'s
// ring; "ompl-v2" closes it as scripted-v2 does (pursuit =
// sim::WithV2Closing(base.pursuit)). INVALID_ARGUMENT naming --policy for
// another name.
absl::StatusOr<PlannerPolicyConfig> PlannerVariant(const std::string& name,
                                                   PlannerPolicyConfig base = {});
// True for the names PlannerVariant accepts (the earlier name too).
bool IsPlannerVariant(const std::string& name);

// What the policy's plans cost, summed since construction.
struct PlanStats {
  int64_t plans = 0;         // Plan calls
  int64_t ompl_plans = 0;    // ... that ran OMPL (the straight motion was blocked)
  double plan_time_s = 0.0;  // wall time of all Plan calls
  double ompl_time_s = 0.0;  // ... of those that ran OMPL
  double max_plan_time_s = 0.0;
  int64_t ompl_iterations = 0;        // planner iterations of all OMPL searches
  int64_t max_plan_iterations = 0;    // ... of the longest one
  std::array<int64_t, 5> outcomes{};  // by PlanOutcome
  int64_t errors = 0;                 // Plan calls that returned an error (hunter tracked directly)
};

class PlannerPolicy : public sim::Policy {
 public:
  // For episodes of `spec` (its codec decodes the observation) in `world`
  // (the static map), which must outlive the policy.
  PlannerPolicy(const sim::EnvSpec& spec, const geometry::World& world,
                const PlannerPolicyConfig& config = {});
  // For episodes over a set of worlds, as sim::LocalBatchedEnv runs them:
  // episode e in worlds[(e + layout_offset) mod worlds.size()] (at least
  // one; they must outlive the policy). Each world's planner is built the
  // first time an episode needs it.
  PlannerPolicy(const sim::EnvSpec& spec, std::vector<const geometry::World*> worlds,
                int64_t layout_offset, const PlannerPolicyConfig& config = {});
  ~PlannerPolicy() override;
  void Act(const sim::BatchStep& step, std::vector<float>* actions) override;
  const PlanStats& stats() const { return stats_; }

 private:
  struct HunterMemory;
  // One world's validity checkers and planner.
  struct MapTools;
  // The tools of the world episode `episode` runs in.
  MapTools& ToolsFor(int64_t episode);
  using View = sim::ObservationView;
  void ActHunter(const View& view, int64_t episode, int hunter, HunterMemory* memory,
                 float* action);
  // The velocity towards the slot round the evader's predicted position,
  // along a path planned (or replanned) to it; the slot tracked directly
  // when no path is found.
  Vec3 Approach(const View& view, const sim::RingTeam& team, const Vec3& slot, double holdoff,
                int64_t episode, int hunter, HunterMemory* memory);
  Vec3 FollowPath(const View& view, HunterMemory* memory) const;
  Vec3 Guard(const View& view, const Vec3& desired, int* side) const;
  Vec3 NearestFree(const Vec3& p, const std::vector<KeepOut>& keep_out) const;
  void Replan(const View& view, const Vec3& goal, std::vector<KeepOut> keep_out, uint32_t seed,
              HunterMemory* memory);

  sim::EnvSpec spec_;
  geometry::Box volume_;
  sim::VehicleParams vehicle_;
  PlannerPolicyConfig config_;
  sim::ObservationCodec codec_;
  sim::RingPursuit pursuit_;
  std::vector<const geometry::World*> worlds_;
  int64_t layout_offset_ = 0;
  std::vector<std::unique_ptr<MapTools>> tools_;  // per world, built when first needed
  MapTools* map_ = nullptr;                       // the tools of the env being acted for
  PlanStats stats_;
  std::vector<int64_t> episode_;      // per env: the episode its memory belongs to
  std::vector<HunterMemory> memory_;  // [env][hunter]
};

}  // namespace auvhunt::planning

#endif  // AUVHUNT_PLANNING_PLANNER_POLICY_H_

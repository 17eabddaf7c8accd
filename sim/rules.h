// The paper's capture rule (docs/model.md#capture-rule-and-termination) and
// reward terms (docs/model.md#rewards) as pure functions of the true state, so
// they can be checked on crafted states.
#ifndef AUVHUNT_SIM_RULES_H_
#define AUVHUNT_SIM_RULES_H_

#include <vector>

#include "geometry/layout.h"
#include "sim/env_config.h"
#include "sim/outcome.h"
#include "sim/vehicle.h"

namespace auvhunt::sim {

// Largest gap (rad) between the bearings of `hunters` around `evader` in the
// XOY plane; a hunter less than 1 m from the evader horizontally covers every
// bearing (gap 0). 2π for no hunters.
double LargestBearingGap(const std::vector<Vec3>& hunters, const Vec3& evader);
// The same over `count` points at `hunters`, without allocating for up to 16.
double LargestBearingGap(const Vec3* hunters, size_t count, const Vec3& evader);

// Every hunter within radius_m (3D), the largest bearing gap ≤ max_gap_deg
// (+1e-9 rad) when gap_rule is on, and the evader's depth within
// [min hunter z − margin, max hunter z + margin]. With 0 < hunters_required <
// hunters.size(), only that many hunters nearest the evader must meet it
// (the capture curriculum, sim/difficulty.h).
bool IsCaptured(const geometry::CaptureSpec& rule, const std::vector<Vec3>& hunters,
                const Vec3& evader, int hunters_required = 0);

// The `k` hunters nearest `evader` (all of them when k is 0 or at least
// their number), nearest first when fewer.
std::vector<Vec3> NearestHunters(const std::vector<Vec3>& hunters, const Vec3& evader, int k);

// Everything the reward of one step depends on.
struct RewardInputs {
  RewardPreset preset = RewardPreset::kPaper;
  double gamma = 0.99;
  std::vector<Vec3> hunters;             // positions after the step
  std::vector<double> prev_target_dist;  // each hunter's distance to the evader before it
  double prev_centroid_dist = 0.0;       // hunters' centroid to the evader before it
  Vec3 evader = Vec3::Zero();            // after the step
  std::vector<double> nearest_obstacle;  // each hunter's nearest sonar hit (range if none)
  Outcome outcome = Outcome::kNone;      // how the step ended the episode, if it did
  // Reward `team` with its team potential: the capture rule and the state
  // before the step.
  bool team_potential = false;
  geometry::CaptureSpec capture;
  int hunters_required = 0;  // the team potential over the k nearest (0 = all)
  std::vector<Vec3> prev_hunters;
  Vec3 prev_evader = Vec3::Zero();
};

// The team capture-margin potential of reward `team` (docs/model.md#rewards):
// −[max(0, max_j d_j − R) + R·max(0, gap − G)/G]/100, the gap term 0 when
// `rule` has no gap rule.
// With 0 < hunters_required < hunters.size(), over that many nearest hunters.
double TeamPotential(const geometry::CaptureSpec& rule, const std::vector<Vec3>& hunters,
                     const Vec3& evader, int hunters_required = 0);

// Per-hunter terms in the order of RewardTermName (safe, encircle, holding,
// hunting, finish, shaping); `terms` is [H][kNumRewardTerms], `reward` [H]
// their sums.
void ComputeRewards(const RewardInputs& in, std::vector<float>* reward, std::vector<float>* terms);

}  // namespace auvhunt::sim

#endif  // AUVHUNT_SIM_RULES_H_

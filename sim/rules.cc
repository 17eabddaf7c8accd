#include "sim/rules.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "absl/container/inlined_vector.h"
#include "absl/types/span.h"
#include "common/angles.h"

namespace auvhunt::sim {
namespace {

constexpr double kDetectionRange = 50.0;  // r_hunting starts within this (m)

}  // namespace

double LargestBearingGap(const std::vector<Vec3>& hunters, const Vec3& evader) {
  return LargestBearingGap(hunters.data(), hunters.size(), evader);
}

double LargestBearingGap(const Vec3* hunters, size_t count, const Vec3& evader) {
  absl::InlinedVector<double, 16> bearings;
  for (const Vec3& p : absl::MakeConstSpan(hunters, count)) {
    const double dx = p.x() - evader.x(), dy = p.y() - evader.y();
    if (std::hypot(dx, dy) < 1.0) return 0.0;
    bearings.push_back(std::atan2(dy, dx));
  }
  if (bearings.empty()) return 2 * kPi;
  std::sort(bearings.begin(), bearings.end());
  double gap = bearings.front() + 2 * kPi - bearings.back();
  for (size_t i = 1; i < bearings.size(); ++i) gap = std::max(gap, bearings[i] - bearings[i - 1]);
  return gap;
}

std::vector<Vec3> NearestHunters(const std::vector<Vec3>& hunters, const Vec3& evader, int k) {
  if (k <= 0 || k >= static_cast<int>(hunters.size())) return hunters;
  std::vector<Vec3> nearest = hunters;
  std::partial_sort(nearest.begin(), nearest.begin() + k, nearest.end(),
                    [&evader](const Vec3& a, const Vec3& b) {
                      return (a - evader).squaredNorm() < (b - evader).squaredNorm();
                    });
  nearest.resize(k);
  return nearest;
}

bool IsCaptured(const geometry::CaptureSpec& rule, const std::vector<Vec3>& all_hunters,
                const Vec3& evader, int hunters_required) {
  if (hunters_required > 0 && hunters_required < static_cast<int>(all_hunters.size())) {
    return IsCaptured(rule, NearestHunters(all_hunters, evader, hunters_required), evader);
  }
  const std::vector<Vec3>& hunters = all_hunters;
  if (hunters.empty()) return false;
  double z_min = std::numeric_limits<double>::infinity();
  double z_max = -z_min;
  for (const auto& p : hunters) {
    if ((p - evader).norm() > rule.radius_m) return false;
    z_min = std::min(z_min, p.z());
    z_max = std::max(z_max, p.z());
  }
  if (evader.z() < z_min - rule.depth_margin_m || evader.z() > z_max + rule.depth_margin_m) {
    return false;
  }
  if (!rule.gap_rule) return true;
  return LargestBearingGap(hunters, evader) <= DegToRad(rule.max_gap_deg) + 1e-9;
}

double TeamPotential(const geometry::CaptureSpec& rule, const std::vector<Vec3>& all_hunters,
                     const Vec3& evader, int hunters_required) {
  if (hunters_required > 0 && hunters_required < static_cast<int>(all_hunters.size())) {
    return TeamPotential(rule, NearestHunters(all_hunters, evader, hunters_required), evader);
  }
  const std::vector<Vec3>& hunters = all_hunters;
  double farthest = 0.0;
  for (const auto& p : hunters) farthest = std::max(farthest, (p - evader).norm());
  const double radius = rule.radius_m;
  double margin = std::max(0.0, farthest - radius);
  if (rule.gap_rule && rule.max_gap_deg > 0) {
    const double max_gap = DegToRad(rule.max_gap_deg);
    margin += radius * std::max(0.0, LargestBearingGap(hunters, evader) - max_gap) / max_gap;
  }
  return -margin / 100.0;
}

void ComputeRewards(const RewardInputs& in, std::vector<float>* reward, std::vector<float>* terms) {
  const int n = static_cast<int>(in.hunters.size());
  const bool shaped = in.preset != RewardPreset::kPaper;
  const bool team = in.preset == RewardPreset::kTeam;
  const bool undiscounted = in.preset == RewardPreset::kProgress || team;
  const double shaping_gamma = undiscounted ? 1.0 : in.gamma;
  const double positive_scale = shaped ? 0.1 : 1.0;
  const double negative_hunting_scale = team ? 0.1 : 1.0;
  reward->assign(n, 0.0f);
  terms->assign(static_cast<size_t>(n) * kNumRewardTerms, 0.0f);
  if (n == 0) return;

  Vec3 centroid = Vec3::Zero();
  for (const auto& p : in.hunters) centroid += p;
  centroid /= n;
  const double centroid_dist = (centroid - in.evader).norm();
  bool any_near = false;
  for (const auto& p : in.hunters) any_near |= (p - in.evader).norm() <= kDetectionRange;
  double finish = 0.0;
  switch (in.outcome) {
    case Outcome::kCapture:
      finish = 100.0;
      break;
    case Outcome::kObstacleCollision:
    case Outcome::kHunterCollision:
    case Outcome::kOutOfBounds:
      finish = -100.0;
      break;
    default:
      break;
  }
  const bool terminal = in.outcome != Outcome::kNone && in.outcome != Outcome::kTimeout;
  // `team` zeroes Φ only at capture; the others at every terminal but timeout.
  const bool phi_zero = team ? in.outcome == Outcome::kCapture : terminal;
  double team_prev = 0.0, team_next = 0.0;
  if (team && in.team_potential) {
    team_prev = TeamPotential(in.capture, in.prev_hunters, in.prev_evader, in.hunters_required);
    team_next = TeamPotential(in.capture, in.hunters, in.evader, in.hunters_required);
  }

  for (int i = 0; i < n; ++i) {
    const Vec3& p = in.hunters[i];
    const double d_obstacle = in.nearest_obstacle[i];
    const double safe = d_obstacle > 40 ? 0.0 : (d_obstacle >= 20 ? -0.5 : -1.0);
    const double d_center = (p - centroid).norm();
    const double encircle = (d_center >= 20 && d_center <= 40) ? 1.0 : 0.0;
    double nearest_other = std::numeric_limits<double>::infinity();
    for (int j = 0; j < n; ++j) {
      if (j != i) nearest_other = std::min(nearest_other, (in.hunters[j] - p).norm());
    }
    double holding;
    if (shaped) {
      holding = nearest_other < 10 ? -1.0 : 0.0;
    } else {
      holding = nearest_other > 30 ? 0.0 : (nearest_other >= 20 ? -0.5 : -1.0);
    }
    const double d_target = (p - in.evader).norm();
    double hunting = 0.0;
    if (any_near) {
      if (d_target < in.prev_target_dist[i]) {
        hunting = 2.0;
      } else if (centroid_dist < in.prev_centroid_dist) {
        hunting = 1.0;
      } else {
        hunting = -1.0 * negative_hunting_scale;
      }
    }
    // Potential-based shaping γΦ(s′) − Φ(s), Φ = −d/100 (+ Φ_team), Φ = 0 at
    // terminal states (`team`: at capture only).
    double shaping = 0.0;
    if (shaped) {
      const double phi_prev = -in.prev_target_dist[i] / 100.0 + team_prev;
      const double phi_next = phi_zero ? 0.0 : -d_target / 100.0 + team_next;
      shaping = shaping_gamma * phi_next - phi_prev;
    }
    const double t[kNumRewardTerms] = {safe,    encircle * positive_scale,
                                       holding, hunting > 0 ? hunting * positive_scale : hunting,
                                       finish,  shaping};
    double total = 0.0;
    for (int k = 0; k < kNumRewardTerms; ++k) {
      (*terms)[i * kNumRewardTerms + k] = static_cast<float>(t[k]);
      total += t[k];
    }
    (*reward)[i] = static_cast<float>(total);
  }
}

}  // namespace auvhunt::sim

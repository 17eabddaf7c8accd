#include "sim/scripted_policy.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "common/angles.h"

namespace auvhunt::sim {

ScriptedPolicy::ScriptedPolicy(const EnvSpec& spec, const geometry::Box& volume,
                               const VehicleParams& vehicle, const ScriptedPolicyConfig& config)
    : spec_(spec), volume_(volume), vehicle_(vehicle), config_(config) {}

ScriptedPolicy::View ScriptedPolicy::Decode(const float* o) const {
  const Vec3 size = volume_.Size();
  const double lh = std::max(size.x(), size.y());
  const double lz = size.z();
  View v;
  for (int a = 0; a < 3; ++a) v.self[a] = volume_.min[a] + (o[a] + 1.0) * 0.5 * size[a];
  v.heading = o[3] * kPi;
  v.u = (o[4] + 1.0) * 0.5 * vehicle_.u_max;
  v.w = o[5] * vehicle_.w_max;
  int n = 7;
  auto target = [&]() {
    double phi = o[n] * kPi;
    if (config_.relative_bearing) phi += v.heading;
    const double dp = o[n + 1] * lh, dz = o[n + 2] * lz;
    n += 3;
    return Vec3(v.self.x() + dp * std::cos(phi), v.self.y() + dp * std::sin(phi), v.self.z() + dz);
  };
  for (int k = 1; k < spec_.num_hunters; ++k) v.mates.push_back(target());
  v.evader = target();
  n += 3;  // centroid: recomputed from the mates
  for (int z = 0; z < 6; ++z) {
    v.sonar_bearing[z] = o[n] * kPi / 4.0;
    v.sonar_distance[z] = o[n + 1] * 50.0;
    n += 2;
  }
  return v;
}

void ScriptedPolicy::ActHunter(const View& view, const Vec3& ve, double* ring_radius,
                               float* action) const {
  const int h = spec_.num_hunters;
  const double speed_e = std::hypot(ve.x(), ve.y());
  const double base = speed_e > 0.1 ? std::atan2(ve.y(), ve.x()) : 0.0;
  // Aim where the evader will be when the slowest hunter (as last heard of)
  // can reach the ring there, on its straight-line course, kept inside the
  // volume; at least lead_s ahead.
  std::vector<const Vec3*> team = {&view.self};
  for (const auto& m : view.mates) team.push_back(&m);
  double gather_time = config_.lead_s;
  for (const Vec3* p : team) {
    double tau = 0.0;
    while (tau < config_.max_gather_s) {
      const Vec3 e = view.evader + tau * ve;
      const Vec3 d = e - *p;
      if (std::hypot(d.x(), d.y()) - *ring_radius <= 0.9 * vehicle_.u_max * tau) break;
      tau += 2.0;
    }
    gather_time = std::max(gather_time, tau);
  }
  Vec3 aim = view.evader + gather_time * ve;
  for (int a = 0; a < 2; ++a) {
    aim[a] = std::clamp(aim[a], volume_.min[a] + config_.aim_margin_m,
                        volume_.max[a] - config_.aim_margin_m);
  }

  // Bearings of every hunter (self first, then mates) around the aim point,
  // relative to the evader's heading; rank = position in bearing order.
  std::vector<double> bearing(h);
  bearing[0] = WrapAngle(std::atan2(view.self.y() - aim.y(), view.self.x() - aim.x()) - base);
  for (int k = 1; k < h; ++k) {
    const Vec3& m = view.mates[k - 1];
    bearing[k] = WrapAngle(std::atan2(m.y() - aim.y(), m.x() - aim.x()) - base);
  }
  std::vector<int> order(h);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return bearing[a] < bearing[b]; });
  const double spacing = 2.0 * kPi / h;
  // Cyclic shift of slots (slot angle = −π + spacing·(rank + shift + ½))
  // that moves the hunters least in total.
  int best_shift = 0;
  double best_cost = 1e300;
  for (int s = 0; s < h; ++s) {
    double cost = 0.0;
    for (int r = 0; r < h; ++r) {
      const double slot = -kPi + spacing * (((r + s) % h) + 0.5);
      cost += std::abs(WrapAngle(bearing[order[r]] - slot));
    }
    if (cost < best_cost) {
      best_cost = cost;
      best_shift = s;
    }
  }
  auto slot_of = [&](int rank, double radius) {
    const double angle = base - kPi + spacing * (((rank + best_shift) % h) + 0.5);
    Vec3 p = aim + radius * Vec3(std::cos(angle), std::sin(angle), 0.0);
    for (int a = 0; a < 3; ++a) {
      p[a] = std::clamp(p[a], volume_.min[a] + config_.wall_margin_m,
                        volume_.max[a] - config_.wall_margin_m);
    }
    return p;
  };
  // Gather on a wide ring, then tighten it once every hunter (as this hunter
  // last heard) holds its slot.
  double worst = 0.0;
  for (int r = 0; r < h; ++r) {
    const int who = order[r];
    const Vec3& p = who == 0 ? view.self : view.mates[who - 1];
    const Vec3 d = slot_of(r, *ring_radius) - p;
    worst = std::max(worst, std::hypot(d.x(), d.y()));
  }
  if (worst < std::max(config_.ready_distance_m, 0.5 * *ring_radius)) {
    *ring_radius = std::max(config_.capture_radius_m, *ring_radius - config_.shrink_rate_m);
  } else {
    *ring_radius = std::min(config_.standoff_radius_m, *ring_radius + config_.grow_rate_m);
  }
  const int my_rank = static_cast<int>(std::find(order.begin(), order.end(), 0) - order.begin());
  Vec3 slot = slot_of(my_rank, *ring_radius);

  // Lead a far slot by the time needed to reach it.
  Vec3 to_slot = slot - view.self;
  const double reach_time = std::min(60.0, to_slot.norm() / (0.9 * vehicle_.u_max));
  if (to_slot.norm() > 30.0) to_slot += ve * reach_time;
  Vec3 desired = ve + config_.gain * to_slot;
  const double horizontal = std::hypot(desired.x(), desired.y());
  if (to_slot.norm() > 30.0 && horizontal > 1e-6) {
    // Far away: full speed towards the slot.
    desired *= vehicle_.u_max / horizontal;
  }

  // Obstacles seen by the sonar push away, harder when near.
  const double push = vehicle_.u_max;
  for (int z = 0; z < 6; ++z) {
    const double d = view.sonar_distance[z];
    if (d >= config_.avoid_range_m) continue;
    const double a = view.heading + view.sonar_bearing[z];
    const double strength = (config_.avoid_range_m - d) / config_.avoid_range_m;
    desired -= 2.0 * push * strength * Vec3(std::cos(a), std::sin(a), 0.0);
    // Steer sideways, away from the side the hit is on.
    const double side = view.sonar_bearing[z] >= 0 ? -1.0 : 1.0;
    const double s = a + side * kPi / 2;
    desired += 1.5 * push * strength * Vec3(std::cos(s), std::sin(s), 0.0);
  }
  // Collaborators (as last heard of) that are too near push away.
  for (const auto& m : view.mates) {
    Vec3 away = view.self - m;
    away.z() *= 0.5;
    const double d = away.norm();
    if (d < config_.mate_range_m && d > 1e-6) {
      desired += 1.5 * push * (config_.mate_range_m - d) / config_.mate_range_m * away / d;
    }
  }
  // The volume's faces push inwards, judged on where the hunter will be in a
  // few seconds at its present velocity.
  const Vec3 velocity(view.u * std::cos(view.heading), view.u * std::sin(view.heading), view.w);
  const Vec3 ahead = view.self + config_.wall_lookahead_s * velocity;
  for (int a = 0; a < 3; ++a) {
    const double margin = a == 2 ? 5.0 : config_.wall_margin_m;
    const double lo = volume_.min[a] + margin, hi = volume_.max[a] - margin;
    if (ahead[a] < lo) desired[a] += push * std::min(2.0, (lo - ahead[a]) / margin + 0.5);
    if (ahead[a] > hi) desired[a] -= push * std::min(2.0, (ahead[a] - hi) / margin + 0.5);
  }

  const double psi_d = std::atan2(desired.y(), desired.x());
  const double dpsi = WrapAngle(psi_d - view.heading);
  double u_d = std::min(vehicle_.u_max, std::hypot(desired.x(), desired.y()));
  if (std::abs(dpsi) > kPi / 2) u_d *= 0.5;  // slow down to turn
  const double w_d = std::clamp(desired.z(), -vehicle_.w_max, vehicle_.w_max);
  const double step = 0.5 * kKnot;
  action[0] = static_cast<float>(std::clamp((u_d - view.u) / step, -1.0, 1.0));
  action[1] = static_cast<float>(std::clamp((w_d - view.w) / step, -1.0, 1.0));
  action[2] = static_cast<float>(std::clamp(dpsi / DegToRad(15.0), -1.0, 1.0));
}

void ScriptedPolicy::Act(const BatchStep& step, std::vector<float>* actions) {
  const int n = static_cast<int>(step.episode.size());
  const int h = spec_.num_hunters;
  const int d = spec_.observation_size();
  actions->assign(static_cast<size_t>(n) * h * 3, 0.0f);
  memory_.resize(n);
  for (int k = 0; k < n; ++k) {
    EnvMemory& mem = memory_[k];
    const float* env_obs = step.observation.data() + static_cast<size_t>(k) * h * d;
    // The evader's position (no delay) is the same for every hunter.
    const View first = Decode(env_obs);
    if (mem.episode != step.episode[k]) {
      mem.episode = step.episode[k];
      mem.evader_velocity = Vec3::Zero();
      mem.ring_radius.assign(h, config_.standoff_radius_m);
    } else {
      mem.evader_velocity = 0.5 * mem.evader_velocity + 0.5 * (first.evader - mem.last_evader);
    }
    mem.last_evader = first.evader;
    for (int i = 0; i < h; ++i) {
      const View view = i == 0 ? first : Decode(env_obs + i * d);
      ActHunter(view, mem.evader_velocity, &mem.ring_radius[i],
                actions->data() + (static_cast<size_t>(k) * h + i) * 3);
    }
  }
}

}  // namespace auvhunt::sim

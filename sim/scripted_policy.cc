#include "sim/scripted_policy.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "common/angles.h"
#include "sim/pursuit.h"

namespace auvhunt::sim {

ScriptedPolicy::ScriptedPolicy(const EnvSpec& spec, const geometry::Box& volume,
                               const VehicleParams& vehicle, const ScriptedPolicyConfig& config)
    : spec_(spec),
      volume_(volume),
      vehicle_(vehicle),
      config_(config),
      decoder_(spec, volume, vehicle, config.relative_bearing) {}

Vec3 ScriptedPolicy::AddSafety(const View& view, Vec3 desired) const {
  const double push = vehicle_.u_max;
  // Obstacles seen by the sonar push away, harder when near, and sideways
  // away from the side the hit is on.
  for (int z = 0; z < 6; ++z) {
    const double d = view.sonar_distance[z];
    if (d >= config_.avoid_range_m) continue;
    const double a = view.heading + view.sonar_bearing[z];
    const double strength = (config_.avoid_range_m - d) / config_.avoid_range_m;
    desired -= 2.0 * push * strength * Vec3(std::cos(a), std::sin(a), 0.0);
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
  return desired;
}

void ScriptedPolicy::RememberObstacles(const View& view, HunterMemory* memory) const {
  std::vector<Vec3>& hits = memory->obstacle_hits;
  for (int z = 0; z < 6; ++z) {
    const double d = view.sonar_distance[z];
    if (d >= 49.5) continue;  // no hit in this zone
    const double a = view.heading + view.sonar_bearing[z];
    const Vec3 hit = Flat(view.self) + d * Vec3(std::cos(a), std::sin(a), 0.0);
    bool known = false;
    for (const auto& old : hits) known |= (old - hit).squaredNorm() < 1.0;
    if (!known) hits.push_back(hit);
  }
  const size_t cap = static_cast<size_t>(std::max(1, config_.max_obstacle_hits));
  if (hits.size() > cap) hits.erase(hits.begin(), hits.end() - cap);
}

Vec3 ScriptedPolicy::SteerClear(const View& view, HunterMemory* memory, const Vec3& desired) const {
  const double speed = std::hypot(desired.x(), desired.y());
  if (speed < 1e-6 || memory->obstacle_hits.empty()) return desired;
  const Vec3 self = Flat(view.self);
  const double base = std::atan2(desired.y(), desired.x());
  const double reach = config_.clear_lookahead_m;
  const double c2 = config_.clearance_m * config_.clearance_m;
  auto clear = [&](double angle) {
    const Vec3 dir(std::cos(angle), std::sin(angle), 0.0);
    for (const auto& hit : memory->obstacle_hits) {
      const Vec3 rel = hit - self;
      const double t = std::clamp(rel.dot(dir), 0.0, reach);
      if ((rel - t * dir).squaredNorm() < c2) return false;
    }
    return true;
  };
  if (clear(base)) {
    memory->detour_side = 0;
    return desired;
  }
  // Least turn that clears, searched on the side taken last time first.
  const int first = memory->detour_side != 0 ? memory->detour_side : 1;
  const double step = DegToRad(10.0);
  for (int k = 1; k <= 18; ++k) {
    for (int side : {first, -first}) {
      const double angle = base + side * k * step;
      if (!clear(angle)) continue;
      memory->detour_side = side;
      return Vec3(speed * std::cos(angle), speed * std::sin(angle), desired.z());
    }
  }
  return Vec3(0.0, 0.0, desired.z());  // boxed in: stop and let the sonar push
}

void ScriptedPolicy::ActHunter(const View& view, HunterMemory* memory, float* action) const {
  const int h = spec_.num_hunters;
  const Vec3& e = view.evader;
  memory->motion.Update(view, config_.drift_smoothing);
  const Vec3& ve = memory->motion.evader_velocity;

  // Bearings of every hunter (self first, then mates) around the evader;
  // rank = position in bearing order. The ring is turned to fit the ranks.
  std::vector<const Vec3*> team = {&view.self};
  for (const auto& m : view.mates) team.push_back(&m);
  const RingOrder ring = OrderOnRing(team, e);
  const std::vector<int>& order = ring.order;
  const double spacing = 2.0 * kPi / h;
  const double rotation = ring.rotation;
  // The shallower half of the team takes the upper layer, the deeper half
  // the lower one.
  int deeper = 0;
  for (int k = 1; k < h; ++k) deeper += team[k]->z() > view.self.z() ? 1 : 0;
  const double my_layer = deeper >= h / 2 ? -1.0 : 1.0;
  double& progress = memory->progress;
  std::vector<double> by_depth(h);
  for (int k = 0; k < h; ++k) by_depth[k] = team[k]->z();
  std::nth_element(by_depth.begin(), by_depth.begin() + h / 2, by_depth.end());
  const double split = by_depth[h / 2];  // the shallowest of the deeper half
  Vec3 centre = e;
  double herd = 0.0;  // how hard the evader is being herded, [0, 1]
  auto slot_of = [&](int rank, double side) {
    const double radius =
        config_.gather_radius_m + progress * (config_.capture_radius_m - config_.gather_radius_m);
    const double gather_layer =
        config_.gather_layer_m + herd * (config_.herd_layer_m - config_.gather_layer_m);
    const double layer = gather_layer + progress * (config_.capture_layer_m - gather_layer);
    const double angle = rotation + spacing * rank;
    Vec3 p = centre + radius * Vec3(std::cos(angle), std::sin(angle), 0.0);
    p.z() += side * layer;
    for (int a = 0; a < 3; ++a) {
      const double margin = a == 2 ? config_.depth_margin_m : config_.wall_margin_m;
      p[a] = std::clamp(p[a], volume_.min[a] + margin, volume_.max[a] - margin);
    }
    return p;
  };
  // How far each hunter is off its slot (ring centred on the evader); the
  // worst one is the laggard.
  auto off_slot = [&](int rank) {
    const Vec3& p = *team[order[rank]];
    return (slot_of(rank, p.z() < split ? -1.0 : 1.0) - p).norm();
  };
  double worst = 0.0, second = 0.0;
  int laggard = 0;
  for (int r = 0; r < h; ++r) {
    const double off = off_slot(r);
    if (off > worst) {
      second = worst;
      worst = off;
      laggard = r;
    } else {
      second = std::max(second, off);
    }
  }
  // When one hunter is far off its slot and the rest are in place, herd the
  // evader towards it: the ring moves away from that hunter, so the evader
  // perceives the hunters opposite and flees towards it.
  const Vec3 lag = Flat(e - *team[order[laggard]]);
  if (progress == 0.0 && worst > config_.herd_distance_m && second < config_.herd_rest_m &&
      lag.norm() > 1e-6) {
    herd = std::min(1.0,
                    config_.herd_gain * (worst - config_.herd_distance_m) / config_.herd_offset_m);
    centre += herd * config_.herd_offset_m * lag.normalized();
  }

  // Close the ring while every hunter (as last heard of) holds its slot;
  // open it again while some hunter is off it, unless the team is already
  // committed to the capture.
  if (worst < config_.ready_distance_m) {
    progress = std::min(1.0, progress + config_.close_rate);
  } else if (progress < config_.commit_progress) {
    progress = std::max(0.0, progress - config_.open_rate);
  }
  const int my_rank = static_cast<int>(std::find(order.begin(), order.end(), 0) - order.begin());
  const Vec3 slot = slot_of(my_rank, my_layer);

  // Off its slot while the ring is open, the hunter keeps out of the
  // evader's perception on the way.
  double holdoff = 0.0;
  if (progress == 0.0 && (slot - view.self).norm() > config_.ready_distance_m) {
    const double reach = config_.evader_perception_m + config_.holdoff_margin_m;
    const double dz = view.self.z() - e.z();
    holdoff = std::sqrt(std::max(0.0, reach * reach - dz * dz));
  }
  Vec3 desired = SlotVelocity(view.self, e, ve, slot, holdoff, config_.gain, vehicle_.u_max);
  desired.z() = ve.z() + config_.depth_gain * (slot.z() - view.self.z());
  desired = AddSafety(view, desired);
  RememberObstacles(view, memory);
  desired = SteerClear(view, memory, desired);
  desired -= memory->motion.drift;  // the command is relative to the water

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
  episode_.resize(n, -1);
  memory_.resize(static_cast<size_t>(n) * h);
  for (int k = 0; k < n; ++k) {
    if (episode_[k] != step.episode[k]) {
      episode_[k] = step.episode[k];
      std::fill_n(memory_.begin() + static_cast<size_t>(k) * h, h, HunterMemory{});
    }
    const float* env_obs = step.observation.data() + static_cast<size_t>(k) * h * d;
    for (int i = 0; i < h; ++i) {
      const size_t slot = static_cast<size_t>(k) * h + i;
      ActHunter(decoder_.Decode(env_obs + i * d), &memory_[slot], actions->data() + slot * 3);
    }
  }
}

}  // namespace auvhunt::sim

#include "sim/ring_pursuit.h"

#include <algorithm>
#include <cmath>

#include "common/angles.h"

namespace auvhunt::sim {

RingPursuit::RingPursuit(const RingPursuitConfig& config, const EnvSpec& spec)
    : config_(config), volume_(spec.volume), vehicle_(spec.episode.vehicle), sonar_(spec.sonar) {}

RingTeam RingPursuit::Arrange(const ObservationView& view) const {
  RingTeam t;
  t.team = {&view.self};
  for (const auto& m : view.mates) t.team.push_back(&m);
  const int h = static_cast<int>(t.team.size());
  t.ring = OrderOnRing(t.team, view.evader);
  // The shallower half of the team takes the upper layer, the deeper half
  // the lower one.
  int deeper = 0;
  for (int k = 1; k < h; ++k) deeper += t.team[k]->z() > view.self.z() ? 1 : 0;
  t.my_layer = deeper >= h / 2 ? -1.0 : 1.0;
  std::vector<double> by_depth(h);
  for (int k = 0; k < h; ++k) by_depth[k] = t.team[k]->z();
  std::nth_element(by_depth.begin(), by_depth.begin() + h / 2, by_depth.end());
  t.split = by_depth[h / 2];
  const std::vector<int>& order = t.ring.order;
  t.my_rank = static_cast<int>(std::find(order.begin(), order.end(), 0) - order.begin());
  return t;
}

Vec3 RingPursuit::Slot(const RingTeam& team, const Vec3& centre, int rank, double side,
                       double progress, double gather_layer) const {
  const RingPursuitConfig& c = config_;
  const double spacing = 2.0 * kPi / static_cast<int>(team.team.size());
  const double radius = c.gather_radius_m + progress * (c.capture_radius_m - c.gather_radius_m);
  const double layer = gather_layer + progress * (c.capture_layer_m - gather_layer);
  const double angle = team.ring.rotation + spacing * rank;
  Vec3 p = centre + radius * Vec3(std::cos(angle), std::sin(angle), 0.0);
  p.z() += side * layer;
  for (int a = 0; a < 3; ++a) {
    const double margin = a == 2 ? c.slot_depth_margin_m : c.slot_wall_margin_m;
    p[a] = std::clamp(p[a], volume_.min[a] + margin, volume_.max[a] - margin);
  }
  return p;
}

OffSlots RingPursuit::MeasureOffSlots(const RingTeam& team, const Vec3& evader,
                                      double progress) const {
  OffSlots off;
  const int h = static_cast<int>(team.team.size());
  for (int r = 0; r < h; ++r) {
    const Vec3& p = *team.team[team.ring.order[r]];
    const double side = p.z() < team.split ? -1.0 : 1.0;
    const double d = (Slot(team, evader, r, side, progress, config_.gather_layer_m) - p).norm();
    if (d > off.worst) {
      off.second = off.worst;
      off.worst = d;
      off.laggard = r;
    } else {
      off.second = std::max(off.second, d);
    }
  }
  return off;
}

RingPursuitConfig WithV2Closing(RingPursuitConfig base) {
  base.ready_distance_m = 60.0;
  base.close_when_committed = true;
  base.steer_offset_m = 6.0;
  base.closing_reach_m = 38.0;
  base.balance_layers = true;
  base.layer_stagger_m = 1.2;
  return base;
}

double RingPursuit::StepProgress(double progress, double worst) const {
  const bool committed = progress > config_.commit_progress;
  double next = progress;
  if (worst < config_.ready_distance_m) {
    next = std::min(1.0, progress + config_.close_rate);
  } else if (!committed) {
    next = std::max(0.0, progress - config_.open_rate);
  }
  if (committed && config_.close_when_committed) next = std::min(1.0, next + config_.close_rate);
  return next;
}

Vec3 RingPursuit::Centre(const Vec3& evader, double progress) const {
  if (progress <= 0.0 || config_.steer_offset_m <= 0.0) return evader;
  const Vec3 outwards = Flat(evader - volume_.Center());
  if (outwards.norm() <= 1e-6) return evader;
  return evader + config_.steer_offset_m * outwards.normalized();
}

Vec3 RingPursuit::ShapeSlot(const ObservationView& view, const RingTeam& team, int hunter,
                            const Vec3& centre, double progress, Vec3 slot) const {
  const RingPursuitConfig& c = config_;
  const Vec3& e = view.evader;
  const double z_min = volume_.min.z() + c.slot_depth_margin_m;
  const double z_max = volume_.max.z() - c.slot_depth_margin_m;
  const bool committed = progress > c.commit_progress;
  if (committed && c.balance_layers) {
    double sum = 0.0;
    int count = 0;
    for (const Vec3* m : team.team) {
      const double dz = m->z() - e.z();
      if ((dz > 0.0) == (team.my_layer > 0.0)) continue;
      sum += std::abs(dz);
      ++count;
    }
    const double wanted = count > 0 ? sum / count - c.layer_slack_m : 0.0;
    if (std::abs(slot.z() - e.z()) < wanted) {
      slot.z() = std::clamp(e.z() + team.my_layer * wanted, z_min, z_max);
    }
  }
  if (c.layer_stagger_m > 0.0) {
    slot.z() =
        std::clamp(slot.z() + team.my_layer * c.layer_stagger_m * (hunter - 2.5), z_min, z_max);
  }
  if (committed && c.closing_reach_m > 0.0) {
    const double dz = view.self.z() - e.z();
    const Vec3 radial = Flat(slot - centre);
    const double r = radial.norm();
    const double layer = std::abs(slot.z() - e.z());
    if (std::abs(dz) > layer && r > 1e-6) {
      const double reach2 = std::min(c.closing_reach_m * c.closing_reach_m, r * r + layer * layer);
      const double wanted = std::sqrt(std::max(0.0, reach2 - dz * dz));
      const double shrunk = std::clamp(wanted, std::min(r, c.min_closing_radius_m), r);
      slot.x() = centre.x() + radial.x() * shrunk / r;
      slot.y() = centre.y() + radial.y() * shrunk / r;
    }
  }
  return slot;
}

double RingPursuit::Holdoff(const ObservationView& view, double progress, const Vec3& slot) const {
  if (progress != 0.0 || !((slot - view.self).norm() > config_.ready_distance_m)) return 0.0;
  const double reach = config_.evader_perception_m + config_.holdoff_margin_m;
  const double dz = view.self.z() - view.evader.z();
  return std::sqrt(std::max(0.0, reach * reach - dz * dz));
}

Vec3 RingPursuit::TrackSlot(const ObservationView& view, const Vec3& evader_velocity,
                            const Vec3& slot, double holdoff) const {
  Vec3 desired = SlotVelocity(view.self, view.evader, evader_velocity, slot, holdoff, config_.gain,
                              vehicle_.u_max);
  desired.z() = evader_velocity.z() + config_.depth_gain * (slot.z() - view.self.z());
  return desired;
}

bool RingPursuit::SonarHit(const ObservationView& view, int zone) const {
  return view.sonar_distance[zone] < sonar_.range_m - 0.5;
}

Vec3 RingPursuit::AddPushes(const ObservationView& view, Vec3 desired) const {
  const RingPursuitConfig& c = config_;
  const double push = vehicle_.u_max;
  // Obstacles seen by the sonar push away, harder when near, and sideways
  // away from the side the hit is on.
  for (int z = 0; z < geometry::kSonarZones; ++z) {
    const double d = view.sonar_distance[z];
    if (!SonarHit(view, z) || d >= c.avoid_range_m) continue;
    const double a = view.heading + view.sonar_bearing[z];
    const double strength = (c.avoid_range_m - d) / c.avoid_range_m;
    desired -= 2.0 * push * strength * Vec3(std::cos(a), std::sin(a), 0.0);
    if (c.sidestep_gain == 0.0) continue;
    const double side = view.sonar_bearing[z] >= 0 ? -1.0 : 1.0;
    const double s = a + side * kPi / 2;
    desired += c.sidestep_gain * push * strength * Vec3(std::cos(s), std::sin(s), 0.0);
  }
  // Collaborators (as last heard of) that are too near push away.
  for (const auto& m : view.mates) {
    Vec3 away = view.self - m;
    away.z() *= 0.5;
    const double d = away.norm();
    if (d < c.mate_range_m && d > 1e-6) {
      desired += 1.5 * push * (c.mate_range_m - d) / c.mate_range_m * away / d;
    }
  }
  // The volume's faces push inwards, judged on where the hunter will be in a
  // few seconds at its present velocity.
  const Vec3 velocity(view.u * std::cos(view.heading), view.u * std::sin(view.heading), view.w);
  const Vec3 ahead = view.self + c.face_lookahead_s * velocity;
  for (int a = 0; a < 3; ++a) {
    const double margin = a == 2 ? c.face_depth_margin_m : c.face_margin_m;
    const double lo = volume_.min[a] + margin, hi = volume_.max[a] - margin;
    if (ahead[a] < lo) desired[a] += push * std::min(2.0, (lo - ahead[a]) / margin + 0.5);
    if (ahead[a] > hi) desired[a] -= push * std::min(2.0, (ahead[a] - hi) / margin + 0.5);
  }
  return desired;
}

void RingPursuit::ToAction(const ObservationView& view, const Vec3& desired, float* action) const {
  const double psi_d = std::atan2(desired.y(), desired.x());
  const double dpsi = WrapAngle(psi_d - view.heading);
  double u_d = std::min(vehicle_.u_max, std::hypot(desired.x(), desired.y()));
  // Slow down to turn: at full speed the turn radius is about 10 m.
  if (std::abs(dpsi) > kPi / 2) {
    u_d *= config_.reverse_speed_factor;
  } else if (config_.ease_turns && std::abs(dpsi) > kPi / 6) {
    u_d *= 0.5 + 0.5 * std::cos(std::abs(dpsi) - kPi / 6);
  }
  const double w_d = std::clamp(desired.z(), -vehicle_.w_max, vehicle_.w_max);
  const double step = 0.5 * kKnot;
  action[0] = static_cast<float>(std::clamp((u_d - view.u) / step, -1.0, 1.0));
  action[1] = static_cast<float>(std::clamp((w_d - view.w) / step, -1.0, 1.0));
  action[2] = static_cast<float>(std::clamp(dpsi / DegToRad(15.0), -1.0, 1.0));
}

}  // namespace auvhunt::sim

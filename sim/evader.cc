#include "sim/evader.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "common/angles.h"

namespace auvhunt::sim {
namespace {

// Rotates unit vector `from` towards unit vector `to` by at most `max_angle`.
Vec3 TurnTowards(const Vec3& from, const Vec3& to, double max_angle) {
  const double cos_angle = std::clamp(from.dot(to), -1.0, 1.0);
  const double angle = std::acos(cos_angle);
  if (angle <= max_angle) return to;
  Vec3 axis = from.cross(to);
  if (axis.norm() < 1e-9) {
    // Opposite directions: turn in the horizontal plane.
    axis = Vec3::UnitZ();
  }
  axis.normalize();
  return Eigen::AngleAxisd(max_angle, axis) * from;
}

}  // namespace

EvaderPolicy::EvaderPolicy(const geometry::World* world, const EvaderParams& params)
    : world_(world),
      params_(params),
      speed_(world->layout().evader.speed_kn * kKnot),
      perception_(world->layout().evader.perception_m),
      flee_k_(world->layout().evader.flee_k_m) {}

EvaderState EvaderPolicy::Start(const Vec3& start) const {
  EvaderState s;
  s.position = start;
  Vec3 dir = world_->layout().evader.goal - start;
  const double vz_max = params_.max_vz_kn * kKnot;
  s.velocity = speed_ * dir.normalized();
  if (std::abs(s.velocity.z()) > vz_max) {
    const double vz = std::copysign(vz_max, s.velocity.z());
    Vec3 h(s.velocity.x(), s.velocity.y(), 0.0);
    s.velocity = h.normalized() * std::sqrt(speed_ * speed_ - vz * vz);
    s.velocity.z() = vz;
  }
  return s;
}

bool EvaderPolicy::PerceivesAny(const Vec3& position, const std::vector<Vec3>& hunters) const {
  for (const auto& h : hunters) {
    if ((h - position).norm() <= perception_) return true;
  }
  return false;
}

Vec3 EvaderPolicy::DecideVelocity(const EvaderState& state, const std::vector<Vec3>& hunters,
                                  double dt, double time_s) const {
  const Vec3& p = state.position;
  Vec3 desired = (world_->layout().evader.goal - p).normalized();

  // Flee from the centroid of the perceived hunters.
  Vec3 centroid = Vec3::Zero();
  int perceived = 0;
  for (const auto& h : hunters) {
    if ((h - p).norm() <= perception_) {
      centroid += h;
      ++perceived;
    }
  }
  if (perceived > 0) {
    centroid /= perceived;
    const Vec3 away = p - centroid;
    const double dist = away.norm();
    if (dist >= 0.1) desired += std::min(flee_k_ / dist, params_.max_flee) * away / dist;
  }

  // Avoid obstacles seen by its own sonar (heading = horizontal velocity).
  const double heading = std::atan2(state.velocity.y(), state.velocity.x());
  const geometry::SonarReading sonar =
      world_->CastSonar(geometry::Pose{p, heading}, geometry::SonarBackend::kAuto, time_s);
  for (const auto& zone : sonar.zones) {
    if (!zone.hit || zone.distance >= params_.avoid_range_m) continue;
    const double a = heading + zone.bearing;
    const Vec3 ray(std::cos(a), std::sin(a), 0.0);
    desired -=
        params_.avoid_gain * (params_.avoid_range_m - zone.distance) / params_.avoid_range_m * ray;
  }
  if (desired.norm() < 1e-9) desired = state.velocity;
  desired.normalize();

  // Turn limit between successive 3D velocities.
  const Vec3 previous = state.velocity.norm() > 1e-9 ? state.velocity.normalized() : desired;
  Vec3 dir = TurnTowards(previous, desired, DegToRad(params_.max_turn_deg));
  Vec3 v = speed_ * dir;

  // Vertical speed limit, keeping the speed.
  const double vz_max = params_.max_vz_kn * kKnot;
  if (std::abs(v.z()) > vz_max) {
    const double vz = std::copysign(vz_max, v.z());
    Vec3 h(v.x(), v.y(), 0.0);
    const double hn = h.norm();
    const double hs = std::sqrt(std::max(0.0, speed_ * speed_ - vz * vz));
    v = hn > 1e-9 ? Vec3(h * (hs / hn)) : Vec3(hs, 0.0, 0.0);
    v.z() = vz;
  }
  // Surface and seabed are walls.
  const double z_lo = world_->volume().min.z() + params_.min_z_margin_m;
  const double z_hi = world_->volume().max.z() - params_.min_z_margin_m;
  const double z_next = p.z() + v.z() * dt;
  if (z_next < z_lo) v.z() = std::max(0.0, (z_lo - p.z()) / dt);
  if (z_next > z_hi) v.z() = std::min(0.0, (z_hi - p.z()) / dt);
  return Slide(p, v, dt, time_s);
}

Vec3 EvaderPolicy::Slide(const Vec3& position, Vec3 velocity, double dt, double time_s) const {
  const double margin = params_.slide_margin_m;
  // Only boxes whose grown box may hold a point the loop tests: the loop
  // only zeroes components, so every such point lies between `position` and
  // position + velocity · dt. Visited in the layout's order, as a loop over
  // all of them would.
  const Vec3 target = position + velocity * dt;
  const Vec3 m = Vec3::Constant(margin + 1e-6);  // + rounding slack: the loop tests each again
  thread_local std::vector<geometry::Box> near;
  world_->BoxesOverlapping(
      geometry::Box{position.cwiseMin(target) - m, position.cwiseMax(target) + m}, time_s, &near);
  for (const auto& box : near) {
    const geometry::Box grown = box.Inflated(margin);
    if (!grown.Contains(position + velocity * dt)) continue;
    // Remove the component along the normal of every face the evader is
    // outside of and moving into.
    for (int axis = 0; axis < 3; ++axis) {
      if (position[axis] <= grown.min[axis] && velocity[axis] > 0) velocity[axis] = 0;
      if (position[axis] >= grown.max[axis] && velocity[axis] < 0) velocity[axis] = 0;
    }
  }
  return velocity;
}

}  // namespace auvhunt::sim

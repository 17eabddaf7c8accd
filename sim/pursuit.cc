#include "sim/pursuit.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "common/angles.h"

namespace auvhunt::sim {

double MaxAlong(const Vec3& base, const Vec3& dir, double limit) {
  const double b = base.dot(dir);
  const double disc = b * b - base.squaredNorm() + limit * limit;
  return disc > 0.0 ? std::max(0.0, -b + std::sqrt(disc)) : 0.0;
}

Vec3 SlotVelocity(const Vec3& self, const Vec3& evader, const Vec3& ve, const Vec3& slot,
                  double holdoff, double gain, double u_max) {
  // Plan in the evader's frame, where the slot and the hold-off disc stand
  // still: head for the slot, or for the tangent point of the disc on the
  // slot's side when the straight line would cut through it.
  const Vec3 q = Flat(self - evader);
  const Vec3 s = Flat(slot - evader);
  const Vec3 ve_h = Flat(ve);
  const double range = q.norm();
  Vec3 dir;
  if (range < holdoff) {
    // Inside the disc: out along the radius, drifting towards the slot side.
    const Vec3 out = range > 1e-6 ? Vec3(q / range) : Vec3(1.0, 0.0, 0.0);
    const Vec3 side = Vec3(-out.y(), out.x(), 0.0) * (CrossZ(out, s) >= 0 ? 1.0 : -1.0);
    dir = (out + 0.5 * side).normalized();
  } else {
    const Vec3 seg = s - q;
    const double len2 = seg.squaredNorm();
    const double t = len2 > 1e-9 ? std::clamp(-q.dot(seg) / len2, 0.0, 1.0) : 0.0;
    Vec3 target = s;
    if ((q + t * seg).norm() < holdoff && t > 0.0 && t < 1.0) {
      const double a = std::atan2(q.y(), q.x());
      const double spread = std::acos(std::clamp(holdoff / range, -1.0, 1.0));
      const double turn = CrossZ(q, s) >= 0 ? 1.0 : -1.0;
      target = holdoff * Vec3(std::cos(a + turn * spread), std::sin(a + turn * spread), 0.0);
    }
    const Vec3 to = target - q;
    dir = to.norm() > 1e-6 ? Vec3(to.normalized()) : Vec3::Zero();
  }
  if (dir.isZero()) return ve_h;
  // Close on the slot at gain · distance, at most as fast as the hunter can
  // while also keeping up with the evader.
  const double closing = std::min(MaxAlong(ve_h, dir, u_max), gain * (s - q).norm());
  return ve_h + closing * dir;
}

void MotionTracker::Update(const ObservationView& view, double smoothing) {
  const Vec3 own_velocity(view.u * std::cos(view.heading), view.u * std::sin(view.heading), view.w);
  if (seen) {
    evader_velocity = view.evader - last_evader;
    const Vec3 sample = view.self - last_self - 0.5 * (own_velocity + last_own_velocity);
    drift += smoothing * (sample - drift);
  }
  seen = true;
  last_evader = view.evader;
  last_self = view.self;
  last_own_velocity = own_velocity;
}

RingOrder OrderOnRing(const std::vector<const Vec3*>& team, const Vec3& center) {
  const int h = static_cast<int>(team.size());
  RingOrder ring;
  ring.bearing.resize(h);
  for (int k = 0; k < h; ++k) {
    ring.bearing[k] = std::atan2(team[k]->y() - center.y(), team[k]->x() - center.x());
  }
  ring.order.resize(h);
  std::iota(ring.order.begin(), ring.order.end(), 0);
  std::sort(ring.order.begin(), ring.order.end(),
            [&](int a, int b) { return ring.bearing[a] < ring.bearing[b]; });
  const double spacing = 2.0 * kPi / h;
  double sx = 0.0, sy = 0.0;
  for (int r = 0; r < h; ++r) {
    const double a = ring.bearing[ring.order[r]] - spacing * r;
    sx += std::cos(a);
    sy += std::sin(a);
  }
  ring.rotation = std::atan2(sy, sx);
  return ring;
}

}  // namespace auvhunt::sim

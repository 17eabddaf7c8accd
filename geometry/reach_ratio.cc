#include "geometry/reach_ratio.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace auvhunt::geometry {
namespace {

// Path length along `dir` (unit) from `start` until it leaves the x/y faces
// of `volume`; infinity when it never does.
double ExitDistance(const Vec3& start, const Vec3& dir, const Box& volume) {
  double exit = std::numeric_limits<double>::infinity();
  for (int axis = 0; axis < 2; ++axis) {
    if (dir[axis] > 0) exit = std::min(exit, (volume.max[axis] - start[axis]) / dir[axis]);
    if (dir[axis] < 0) exit = std::min(exit, (volume.min[axis] - start[axis]) / dir[axis]);
  }
  return std::max(0.0, exit);
}

}  // namespace

ReachReport ComputeReachRatio(const Layout& layout, const ReachOptions& options) {
  ReachReport report;
  const Vec3 start = layout.evader.start;
  const Vec3 offset = layout.evader.goal - start;
  const double course_length = offset.norm();
  const Vec3 dir = course_length > 0 ? Vec3(offset / course_length) : Vec3::Zero();
  const double speed = layout.evader.speed_kn * kKnot;
  const double horizon = layout.max_steps * options.step_s;

  const double exit = ExitDistance(start, dir, layout.volume);
  report.escape_time_s = exit <= course_length ? std::min(exit / speed, horizon) : horizon;

  auto evader_at = [&](double t) -> Vec3 {
    return start + dir * std::min(speed * t, course_length);
  };
  const double r2 = layout.capture.radius_m * layout.capture.radius_m;
  const double u = options.hunter_surge_mps;
  const double w = options.hunter_heave_mps;
  const int grid_steps =
      static_cast<int>(std::floor(report.escape_time_s / options.time_resolution_s));

  for (const auto& hunter : layout.hunters) {
    double reached = report.escape_time_s;
    for (int k = 0; k <= grid_steps; ++k) {
      const double t = k * options.time_resolution_s;
      const Vec3 d = evader_at(t) - hunter.pos;
      const double horizontal = std::max(0.0, std::hypot(d.x(), d.y()) - u * t);
      const double vertical = std::max(0.0, std::abs(d.z()) - w * t);
      if (horizontal * horizontal + vertical * vertical <= r2) {
        reached = std::min(t, report.escape_time_s);
        break;
      }
    }
    report.hunter_times_s.push_back(reached);
  }
  double slowest = -1.0;
  for (size_t i = 0; i < report.hunter_times_s.size(); ++i) {
    if (report.hunter_times_s[i] > slowest) {
      slowest = report.hunter_times_s[i];
      report.slowest_hunter = static_cast<int>(i);
    }
  }
  report.ratio = report.escape_time_s > 0 ? std::max(0.0, slowest) / report.escape_time_s : 1.0;
  return report;
}

}  // namespace auvhunt::geometry

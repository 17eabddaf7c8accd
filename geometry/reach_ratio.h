// The reach ratio of a layout
// (docs/layouts.md#reach-ratio-how-hard-a-layout-is): how early every hunter
// could be within the capture radius of the evader's unchased straight course,
// as a share of that course's escape time. A difficulty index, not a proof: a
// chased evader leaves its straight course.
#ifndef AUVHUNT_GEOMETRY_REACH_RATIO_H_
#define AUVHUNT_GEOMETRY_REACH_RATIO_H_

#include <vector>

#include "common/angles.h"
#include "geometry/layout.h"

namespace auvhunt::geometry {

// What the ratio assumes. Defaults follow
// docs/layouts.md#reach-ratio-how-hard-a-layout-is.
struct ReachOptions {
  double hunter_surge_mps = 5.0 * kKnot;  // full surge, m/s, > 0
  double hunter_heave_mps = 2.0 * kKnot;  // full heave, m/s, > 0 (independent of surge)
  double time_resolution_s = 0.5;         // the grid on which t_i is searched, > 0
  // One simulation step (docs/model.md#actions): max_steps·step_s caps t_esc.
  double step_s = 1.0;
};

// The ratio and the times behind it.
struct ReachReport {
  double ratio = 0.0;                  // max_i t_i / t_esc, in [0, 1]
  double escape_time_s = 0.0;          // t_esc: the course leaves the x/y faces (or max_steps)
  std::vector<double> hunter_times_s;  // t_i per hunter, capped at t_esc
  int slowest_hunter = -1;             // argmax_i t_i
  // True when some hunter cannot reach the course before it escapes.
  bool unreachable() const { return ratio >= 1.0; }
};

// The warning `validate` prints for a ratio >= 1.
inline constexpr char kUnreachableWarning[] =
    "the hunters cannot reach the evader's unchased course before it escapes";

// The reach ratio of a validated layout. The evader moves from its start
// straight towards its goal at evader.speed_kn (stopping at a goal inside the
// volume); t_esc is the first time it leaves the volume's x/y faces, at most
// max_steps·step_s; hunter i's t_i is the first grid time t <= t_esc with
// max(0, d_xy − u·t)² + max(0, |dz| − w·t)² <= R² (R the capture radius),
// else t_esc. The current is ignored.
ReachReport ComputeReachRatio(const Layout& layout, const ReachOptions& options = {});

}  // namespace auvhunt::geometry

#endif  // AUVHUNT_GEOMETRY_REACH_RATIO_H_

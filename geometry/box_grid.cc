#include "geometry/box_grid.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "geometry/ray_box.h"

namespace auvhunt::geometry {

BoxGrid::BoxGrid(const std::vector<Box>& boxes) : boxes_(boxes) {
  double x1 = -std::numeric_limits<double>::infinity(), y1 = x1;
  x0_ = y0_ = std::numeric_limits<double>::infinity();
  for (const Box& b : boxes_) {
    x0_ = std::min(x0_, b.min.x() - kSlackM);
    y0_ = std::min(y0_, b.min.y() - kSlackM);
    x1 = std::max(x1, b.max.x() + kSlackM);
    y1 = std::max(y1, b.max.y() + kSlackM);
  }
  const double area = (x1 - x0_) * (y1 - y0_);
  cell_ = std::clamp(std::sqrt(area / std::max<size_t>(1, boxes_.size())), kMinCellM, kMaxCellM);
  cell_ = std::max(cell_, std::sqrt(area / kMaxCells));
  nx_ = std::max(1, static_cast<int>(std::ceil((x1 - x0_) / cell_)));
  ny_ = std::max(1, static_cast<int>(std::ceil((y1 - y0_) / cell_)));
  // Two passes: count each cell's boxes, then fill (compressed rows).
  auto span = [&](const Box& b, int* ix0, int* ix1, int* iy0, int* iy1) {
    *ix0 =
        std::clamp(static_cast<int>(std::floor((b.min.x() - kSlackM - x0_) / cell_)), 0, nx_ - 1);
    *ix1 =
        std::clamp(static_cast<int>(std::floor((b.max.x() + kSlackM - x0_) / cell_)), 0, nx_ - 1);
    *iy0 =
        std::clamp(static_cast<int>(std::floor((b.min.y() - kSlackM - y0_) / cell_)), 0, ny_ - 1);
    *iy1 =
        std::clamp(static_cast<int>(std::floor((b.max.y() + kSlackM - y0_) / cell_)), 0, ny_ - 1);
  };
  start_.assign(static_cast<size_t>(nx_) * ny_ + 1, 0);
  for (const Box& b : boxes_) {
    int ix0, ix1, iy0, iy1;
    span(b, &ix0, &ix1, &iy0, &iy1);
    for (int iy = iy0; iy <= iy1; ++iy)
      for (int ix = ix0; ix <= ix1; ++ix) ++start_[iy * nx_ + ix + 1];
  }
  for (size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
  items_.resize(start_.back());
  std::vector<int> fill(start_.begin(), start_.end() - 1);
  for (size_t i = 0; i < boxes_.size(); ++i) {
    int ix0, ix1, iy0, iy1;
    span(boxes_[i], &ix0, &ix1, &iy0, &iy1);
    for (int iy = iy0; iy <= iy1; ++iy)
      for (int ix = ix0; ix <= ix1; ++ix) items_[fill[iy * nx_ + ix]++] = static_cast<int>(i);
  }
}

double BoxGrid::CastHorizontal(const Vec3& origin, const Vec3& direction, double max_range) const {
  // The part of the ray over the grid: [t_in, t_out].
  double t_in = 0.0, t_out = max_range;
  const double lo[2] = {x0_, y0_};
  const double hi[2] = {x0_ + nx_ * cell_, y0_ + ny_ * cell_};
  for (int a = 0; a < 2; ++a) {
    if (direction[a] == 0.0) {
      if (origin[a] < lo[a] || origin[a] > hi[a]) return max_range;
      continue;
    }
    double t0 = (lo[a] - origin[a]) / direction[a];
    double t1 = (hi[a] - origin[a]) / direction[a];
    if (t0 > t1) std::swap(t0, t1);
    t_in = std::max(t_in, t0);
    t_out = std::min(t_out, t1);
  }
  if (t_in > t_out) return max_range;
  const double px = origin.x() + t_in * direction.x();
  const double py = origin.y() + t_in * direction.y();
  int ix = std::clamp(static_cast<int>(std::floor((px - x0_) / cell_)), 0, nx_ - 1);
  int iy = std::clamp(static_cast<int>(std::floor((py - y0_) / cell_)), 0, ny_ - 1);
  const double inf = std::numeric_limits<double>::infinity();
  const int step_x = direction.x() > 0 ? 1 : -1;
  const int step_y = direction.y() > 0 ? 1 : -1;
  const double dx = std::abs(direction.x()), dy = std::abs(direction.y());
  auto next_boundary = [&](int i, int step, double o, double lo0, double d) {
    if (d == 0.0) return inf;
    const double edge = lo0 + (step > 0 ? i + 1 : i) * cell_;
    return (edge - o) / d;
  };
  double t_max_x = next_boundary(ix, step_x, origin.x(), x0_, direction.x());
  double t_max_y = next_boundary(iy, step_y, origin.y(), y0_, direction.y());
  const double t_delta_x = dx > 0 ? cell_ / dx : inf;
  const double t_delta_y = dy > 0 ? cell_ / dy : inf;
  double best = max_range;
  for (;;) {
    const int c = iy * nx_ + ix;
    for (int k = start_[c]; k < start_[c + 1]; ++k) {
      best = std::min(best, RayBoxDistance(origin, direction, boxes_[items_[k]], best));
    }
    // Every box not yet tested is first hit beyond this cell, past t_exit
    // by at least the slack (a box within the slack of the cell is in it).
    const double t_exit = std::min(t_max_x, t_max_y);
    if (best <= t_exit || t_exit >= t_out) break;
    if (t_max_x < t_max_y) {
      ix += step_x;
      t_max_x += t_delta_x;
    } else {
      iy += step_y;
      t_max_y += t_delta_y;
    }
    if (ix < 0 || ix >= nx_ || iy < 0 || iy >= ny_) break;
  }
  return best;
}

}  // namespace auvhunt::geometry

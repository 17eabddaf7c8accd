#include "geometry/box_grid.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace auvhunt::geometry {

BoxGrid::BoxGrid(const std::vector<Box>& boxes) {
  double x1 = -std::numeric_limits<double>::infinity(), y1 = x1;
  x0_ = y0_ = std::numeric_limits<double>::infinity();
  for (const Box& b : boxes) {
    x0_ = std::min(x0_, b.min.x() - kSlackM);
    y0_ = std::min(y0_, b.min.y() - kSlackM);
    x1 = std::max(x1, b.max.x() + kSlackM);
    y1 = std::max(y1, b.max.y() + kSlackM);
  }
  const double area = (x1 - x0_) * (y1 - y0_);
  cell_ = std::clamp(std::sqrt(area / std::max<size_t>(1, boxes.size())), kMinCellM, kMaxCellM);
  cell_ = std::max(cell_, std::sqrt(area / kMaxCells));
  inv_cell_ = 1.0 / cell_;
  nx_ = std::max(1, static_cast<int>(std::ceil((x1 - x0_) / cell_)));
  ny_ = std::max(1, static_cast<int>(std::ceil((y1 - y0_) / cell_)));
  // Two passes: count each cell's boxes, then fill (compressed rows).
  auto span = [&](const Box& b, int* ix0, int* ix1, int* iy0, int* iy1) {
    *ix0 = CellX(b.min.x() - kSlackM);
    *ix1 = CellX(b.max.x() + kSlackM);
    *iy0 = CellY(b.min.y() - kSlackM);
    *iy1 = CellY(b.max.y() + kSlackM);
  };
  start_.assign(static_cast<size_t>(nx_) * ny_ + 1, 0);
  for (const Box& b : boxes) {
    int ix0, ix1, iy0, iy1;
    span(b, &ix0, &ix1, &iy0, &iy1);
    for (int iy = iy0; iy <= iy1; ++iy) {
      for (int ix = ix0; ix <= ix1; ++ix) ++start_[iy * nx_ + ix + 1];
    }
  }
  for (size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
  items_.resize(start_.back());
  item_boxes_.resize(start_.back());
  std::vector<int> fill(start_.begin(), start_.end() - 1);
  for (size_t i = 0; i < boxes.size(); ++i) {
    int ix0, ix1, iy0, iy1;
    span(boxes[i], &ix0, &ix1, &iy0, &iy1);
    for (int iy = iy0; iy <= iy1; ++iy)
      for (int ix = ix0; ix <= ix1; ++ix) {
        const int k = fill[iy * nx_ + ix]++;
        items_[k] = static_cast<int>(i);
        item_boxes_[k] = boxes[i];
      }
  }
}

namespace {

// RayBoxDistance(origin, direction, box, max_range) for a horizontal
// direction, bit for bit: the same slabs in the same order, with each
// axis's 1 / direction computed once per ray instead of once per box (z, whose
// direction is 0, can only reject, so it is tested first).
struct HorizontalRay {
  HorizontalRay(const Vec3& o, const Vec3& d) : origin(o) {
    for (int a = 0; a < 2; ++a) {
      flat[a] = std::abs(d[a]) < 1e-12;
      inv[a] = 1.0 / d[a];  // inf along an axis the ray does not move on
    }
  }
  double Distance(const Box& box, double max_range) const {
    if (origin.z() < box.min.z() || origin.z() > box.max.z()) return max_range;
    double t_near = 0.0;
    double t_far = max_range;
    for (int a = 0; a < 2; ++a) {
      if (flat[a]) {
        if (origin[a] < box.min[a] || origin[a] > box.max[a]) return max_range;
        continue;
      }
      double t0 = (box.min[a] - origin[a]) * inv[a];
      double t1 = (box.max[a] - origin[a]) * inv[a];
      if (t0 > t1) std::swap(t0, t1);
      t_near = std::max(t_near, t0);
      t_far = std::min(t_far, t1);
      if (t_near > t_far) return max_range;
    }
    return t_near;
  }
  Vec3 origin;
  bool flat[2];
  double inv[2];
};

}  // namespace

bool BoxGrid::Covers(const Vec3& p) const {
  return p.x() >= x0_ && p.x() <= x0_ + nx_ * cell_ && p.y() >= y0_ && p.y() <= y0_ + ny_ * cell_;
}

double BoxGrid::CastHorizontal(const Vec3& origin, const Vec3& direction, double max_range) const {
  if (Covers(origin)) {
    return Walk(origin, direction, CellX(origin.x()), CellY(origin.y()), max_range, max_range);
  }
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
  if (!(t_in <= t_out)) return max_range;
  return Walk(origin, direction, CellX(origin.x() + t_in * direction.x()),
              CellY(origin.y() + t_in * direction.y()), t_out, max_range);
}

void BoxGrid::CastHorizontalFan(const Vec3& origin, const Vec3* directions, int count, int group,
                                double max_range, double* distances) const {
  const bool covered = Covers(origin);
  const int ix = covered ? CellX(origin.x()) : 0, iy = covered ? CellY(origin.y()) : 0;
  double nearest = max_range;
  for (int j = 0; j < count; ++j) {
    if (j % group == 0) nearest = max_range;
    // A ray needs to go only as far as its group's nearest hit so far.
    const double d = covered ? Walk(origin, directions[j], ix, iy, nearest, nearest)
                             : CastHorizontal(origin, directions[j], nearest);
    distances[j] = d;
    nearest = std::min(nearest, d);
  }
}

double BoxGrid::Walk(const Vec3& origin, const Vec3& direction, int ix, int iy, double t_out,
                     double max_range) const {
  const HorizontalRay slabs(origin, direction);
  const double inf = std::numeric_limits<double>::infinity();
  const int step_x = direction.x() > 0 ? 1 : -1;
  const int step_y = direction.y() > 0 ? 1 : -1;
  // Distances to the next column / row boundary, and between them. Rounding
  // moves a boundary by far less than kSlackM, which every box's listing
  // leaves on each side, so no box is skipped.
  double t_max_x = direction.x() == 0.0
                       ? inf
                       : (x0_ + (step_x > 0 ? ix + 1 : ix) * cell_ - origin.x()) * slabs.inv[0];
  double t_max_y = direction.y() == 0.0
                       ? inf
                       : (y0_ + (step_y > 0 ? iy + 1 : iy) * cell_ - origin.y()) * slabs.inv[1];
  const double t_delta_x = direction.x() == 0.0 ? inf : cell_ * std::abs(slabs.inv[0]);
  const double t_delta_y = direction.y() == 0.0 ? inf : cell_ * std::abs(slabs.inv[1]);
  double best = max_range;
  for (;;) {
    const int c = iy * nx_ + ix;
    for (int k = start_[c]; k < start_[c + 1]; ++k) {
      best = std::min(best, slabs.Distance(item_boxes_[k], best));
    }
    // Every box not yet tested is first hit beyond this cell, past t_exit
    // by at least the slack (a box within the slack of the cell is in it).
    const double t_exit = std::min(t_max_x, t_max_y);
    if (best <= t_exit || t_exit >= t_out) break;
    if (t_max_x < t_max_y) {
      ix += step_x;
      if (ix < 0 || ix >= nx_) break;
      t_max_x += t_delta_x;
    } else {
      iy += step_y;
      if (iy < 0 || iy >= ny_) break;
      t_max_y += t_delta_y;
    }
  }
  return best;
}

}  // namespace auvhunt::geometry

#include "geometry/box_grid.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace auvhunt::geometry {

size_t BoxGrid::BytesFor(int64_t cells, int64_t listings) {
  // Per listing: its box index, the box and its first cell; per cell: its
  // start in the compressed rows (and one past the last).
  constexpr size_t kPerListing = sizeof(int) + sizeof(Box) + sizeof(FirstCell);
  return static_cast<size_t>(listings) * kPerListing + static_cast<size_t>(cells + 1) * sizeof(int);
}

BoxGridPlan BoxGrid::Plan(const std::vector<Box>& boxes, size_t max_bytes) {
  BoxGridPlan plan;
  double x1 = -std::numeric_limits<double>::infinity(), y1 = x1;
  plan.x0 = plan.y0 = std::numeric_limits<double>::infinity();
  for (const Box& b : boxes) {
    plan.x0 = std::min(plan.x0, b.min.x() - kSlackM);
    plan.y0 = std::min(plan.y0, b.min.y() - kSlackM);
    x1 = std::max(x1, b.max.x() + kSlackM);
    y1 = std::max(y1, b.max.y() + kSlackM);
  }
  const double area = (x1 - plan.x0) * (y1 - plan.y0);
  double cell =
      std::clamp(std::sqrt(area / std::max<size_t>(1, boxes.size())), kMinCellM, kMaxCellM);
  cell = std::max(cell, std::sqrt(area / kMaxCells));
  for (;;) {
    const double inv = 1.0 / cell;
    const int nx = std::max(1, static_cast<int>(std::ceil((x1 - plan.x0) / cell)));
    const int ny = std::max(1, static_cast<int>(std::ceil((y1 - plan.y0) / cell)));
    // Each box's cells from its span alone, as the build lists them.
    int64_t listings = 0;
    for (const Box& b : boxes) {
      const int64_t columns = CellIndex(b.max.x() + kSlackM, plan.x0, inv, nx) -
                              CellIndex(b.min.x() - kSlackM, plan.x0, inv, nx) + 1;
      const int64_t rows = CellIndex(b.max.y() + kSlackM, plan.y0, inv, ny) -
                           CellIndex(b.min.y() - kSlackM, plan.y0, inv, ny) + 1;
      listings += columns * rows;
    }
    plan.cell_m = cell;
    plan.nx = nx;
    plan.ny = ny;
    plan.listings = listings;
    plan.bytes = BytesFor(static_cast<int64_t>(nx) * ny, listings);
    const bool fits = plan.bytes <= max_bytes && listings <= std::numeric_limits<int>::max();
    if (fits || (nx == 1 && ny == 1)) return plan;
    cell *= 2.0;
  }
}

BoxGrid::BoxGrid(const std::vector<Box>& boxes, size_t max_bytes) {
  const BoxGridPlan plan = Plan(boxes, max_bytes);
  x0_ = plan.x0;
  y0_ = plan.y0;
  cell_ = plan.cell_m;
  inv_cell_ = 1.0 / cell_;
  nx_ = plan.nx;
  ny_ = plan.ny;
  // Count each cell's boxes, then fill (compressed rows).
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
  item_first_.resize(start_.back());
  // Each cell's next free listing, kept in start_ shifted by one: after the
  // fill, start_[c] is where cell c begins again.
  for (size_t i = 0; i < boxes.size(); ++i) {
    int ix0, ix1, iy0, iy1;
    span(boxes[i], &ix0, &ix1, &iy0, &iy1);
    for (int iy = iy0; iy <= iy1; ++iy)
      for (int ix = ix0; ix <= ix1; ++ix) {
        const int k = start_[iy * nx_ + ix]++;
        items_[k] = static_cast<int>(i);
        item_boxes_[k] = boxes[i];
        item_first_[k] = FirstCell{ix0, iy0};
      }
  }
  for (size_t c = start_.size() - 1; c > 0; --c) start_[c] = start_[c - 1];
  start_[0] = 0;
}

namespace {

// The smaller of `best` and where a horizontal ray enters a box's footprint
// (RayBoxDistance's x and y slabs, in its order, capped at `best`), from the
// footprint's offsets from the ray's origin (x0, x1, y0, y1) and the ray's
// 1 / direction: without branches, for a ray that moves along both axes.
// The early rejections are left to the end, where they reject the same
// boxes (t_near only grows and t_far only shrinks).
inline double NearerEntry(double x0, double x1, double y0, double y1, double inv_x, double inv_y,
                          double best) {
  double t0 = x0 * inv_x;
  double t1 = x1 * inv_x;
  double t_near = std::max(0.0, std::min(t0, t1));
  double t_far = std::min(best, std::max(t0, t1));
  t0 = y0 * inv_y;
  t1 = y1 * inv_y;
  t_near = std::max(t_near, std::min(t0, t1));
  t_far = std::min(t_far, std::max(t0, t1));
  return t_near <= t_far ? t_near : best;
}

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
  // The smaller of `best` and Distance(box, best), for a ray that moves
  // along both axes.
  double Nearer(const Box& box, double best) const {
    if (origin.z() < box.min.z() || origin.z() > box.max.z()) return best;
    return NearerEntry(box.min.x() - origin.x(), box.max.x() - origin.x(), box.min.y() - origin.y(),
                       box.max.y() - origin.y(), inv[0], inv[1], best);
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
  group = std::max(group, 1);
  for (int g = 0; g < count; g += group) {
    const int n = std::min(group, count - g);
    if (covered && CastWedge(origin, directions + g, n, max_range, distances + g)) continue;
    double nearest = max_range;
    for (int j = g; j < g + n; ++j) {
      // A ray needs to go only as far as its group's nearest hit so far.
      const double d = covered ? Walk(origin, directions[j], ix, iy, nearest, nearest)
                               : CastHorizontal(origin, directions[j], nearest);
      distances[j] = d;
      nearest = std::min(nearest, d);
    }
  }
}

namespace {

// The rays of a wedge side by side (kLanes of them, the last ones repeated
// to fill), so that a box is tested against all of them at once.
template <int kLanes>
struct WedgeRays {
  double inv[2][kLanes];
  double best[kLanes];
  // best[j] = min(best[j], Distance(box, best[j])) of ray j, for rays that
  // move along both axes (HorizontalRay::Nearer, lane by lane): the box's
  // offsets from the shared origin are computed once for all.
  void Test(const Vec3& origin, const Box& box) {
    if (origin.z() < box.min.z() || origin.z() > box.max.z()) return;
    const double x0 = box.min.x() - origin.x(), x1 = box.max.x() - origin.x();
    const double y0 = box.min.y() - origin.y(), y1 = box.max.y() - origin.y();
    for (int j = 0; j < kLanes; ++j) {
      best[j] = NearerEntry(x0, x1, y0, y1, inv[0][j], inv[1][j], best[j]);
    }
  }
};

}  // namespace

bool BoxGrid::CastWedge(const Vec3& origin, const Vec3* directions, int count, double max_range,
                        double* distances) const {
  static_assert(kMaxWedgeRays == 8, "a lane count for every group size up to kMaxWedgeRays");
  switch ((count + 1) / 2) {
    case 1:
      return CastWedgeOf<2>(origin, directions, count, max_range, distances);
    case 2:
      return CastWedgeOf<4>(origin, directions, count, max_range, distances);
    case 3:
      return CastWedgeOf<6>(origin, directions, count, max_range, distances);
    case 4:
      return CastWedgeOf<8>(origin, directions, count, max_range, distances);
    default:
      return false;
  }
}

template <int kLanes>
bool BoxGrid::CastWedgeOf(const Vec3& origin, const Vec3* directions, int count, double max_range,
                          double* distances) const {
  // The slices are the columns (axis 0) or the rows (axis 1): an axis along
  // which every ray moves, the same way; and no ray may be flat on either.
  double least[2] = {std::numeric_limits<double>::infinity(),
                     std::numeric_limits<double>::infinity()};
  bool same_way[2] = {true, true};
  for (int j = 0; j < count; ++j) {
    for (int a = 0; a < 2; ++a) {
      if (!(std::abs(directions[j][a]) >= 1e-12)) return false;  // also NaN
      least[a] = std::min(least[a], std::abs(directions[j][a]));
      same_way[a] = same_way[a] && (directions[j][a] > 0) == (directions[0][a] > 0);
    }
  }
  const int a = same_way[0] && (!same_way[1] || least[0] >= least[1]) ? 0 : 1;
  if (!same_way[a]) return false;
  const int b = 1 - a;  // the axis across the slices
  const int step = directions[0][a] > 0 ? 1 : -1;
  const int slices = a == 0 ? nx_ : ny_;
  const double lo_a = a == 0 ? x0_ : y0_;
  const double inf = std::numeric_limits<double>::infinity();
  // Lane j holds ray min(j, count - 1); 1 / direction as HorizontalRay has it.
  WedgeRays<kLanes> rays;
  double across_dir[kLanes], t_in[kLanes], t_out[kLanes];
  for (int j = 0; j < kLanes; ++j) {
    const Vec3& d = directions[std::min(j, count - 1)];
    rays.inv[0][j] = 1.0 / d.x();
    rays.inv[1][j] = 1.0 / d.y();
    across_dir[j] = d[b];
    rays.best[j] = max_range;
    t_in[j] = 0.0;
  }
  double reach = max_range;
  for (int slice = a == 0 ? CellX(origin.x()) : CellY(origin.y()); slice >= 0 && slice < slices;
       slice += step) {
    // Where each ray leaves the slice, and the span across the slices that
    // the rays cover in it up to `reach` (no hit beyond the group's nearest
    // so far can be the group's answer).
    const double from_origin = lo_a + (step > 0 ? slice + 1 : slice) * cell_ - origin[a];
    double leave = inf, lo_b = inf, hi_b = -inf;
    for (int j = 0; j < kLanes; ++j) {
      t_out[j] = from_origin * rays.inv[a][j];
      leave = std::min(leave, t_out[j]);
      const double b0 = origin[b] + std::min(t_in[j], reach) * across_dir[j];
      const double b1 = origin[b] + std::min(t_out[j], reach) * across_dir[j];
      lo_b = std::min(lo_b, std::min(b0, b1));
      hi_b = std::max(hi_b, std::max(b0, b1));
    }
    const int first = b == 0 ? CellX(lo_b) : CellY(lo_b);
    const int last = b == 0 ? CellX(hi_b) : CellY(hi_b);
    for (int across = first; across <= last; ++across) {
      const int c = a == 0 ? across * nx_ + slice : slice * nx_ + across;
      for (int k = start_[c]; k < start_[c + 1]; ++k) rays.Test(origin, item_boxes_[k]);
    }
    // Every box not yet tested is first hit by ray j beyond t_out[j] (as in
    // Walk), so once the group's nearest hit is no further than the nearest
    // of them, no ray can come nearer: the group's answer is final.
    double nearest = max_range;
    for (int j = 0; j < kLanes; ++j) nearest = std::min(nearest, rays.best[j]);
    if (nearest <= leave || leave >= max_range) break;
    reach = nearest;
    for (int j = 0; j < kLanes; ++j) t_in[j] = t_out[j];
  }
  for (int j = 0; j < count; ++j) distances[j] = rays.best[j];
  return true;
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
    if (slabs.flat[0] || slabs.flat[1]) {
      for (int k = start_[c]; k < start_[c + 1]; ++k) {
        best = std::min(best, slabs.Distance(item_boxes_[k], best));
      }
    } else {
      for (int k = start_[c]; k < start_[c + 1]; ++k) best = slabs.Nearer(item_boxes_[k], best);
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

// A uniform grid over the boxes' horizontal footprints, for the sonar's
// horizontal rays and the vehicles' collision checks: a ray visits the cells
// it crosses in order (Amanatides & Woo's traversal) and stops at the first
// cell past which no box can be hit sooner, so its cost grows with the boxes
// along it, not with all of them; a query box visits the cells under it.
#ifndef AUVHUNT_GEOMETRY_BOX_GRID_H_
#define AUVHUNT_GEOMETRY_BOX_GRID_H_

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "geometry/box.h"

namespace auvhunt::geometry {

// A grid's shape and what it takes, known before anything is allocated.
struct BoxGridPlan {
  double x0 = 0, y0 = 0;  // the grid's lower corner (m)
  double cell_m = 1.0;    // the cells' side (m)
  int nx = 1, ny = 1;     // columns and rows
  int64_t listings = 0;   // box entries over all cells (a box in k cells counts k)
  size_t bytes = 0;       // what the grid's arrays take: BoxGrid::BytesFor(nx * ny, listings)
};

class BoxGrid {
 public:
  // The most bytes a grid takes unless told otherwise (WorldOptions.max_grid_bytes).
  static constexpr size_t kDefaultMaxBytes = size_t{64} << 20;

  // The grid BoxGrid(boxes, max_bytes) builds (at least one box), from a
  // count pass over the boxes alone: cells square, about one box spacing on
  // a side (kMinCellM to kMaxCellM, larger when needed to keep about
  // kMaxCells of them), then doubled until the listings fit `max_bytes`.
  // Large boxes are listed in every cell they cover, so 4096 boxes that
  // each cover the volume would list 4096 × cells; doubling ends at one cell
  // at the latest, where every box is listed once. The answers do not
  // depend on the cell (every query is exact), only the time they take.
  static BoxGridPlan Plan(const std::vector<Box>& boxes, size_t max_bytes = kDefaultMaxBytes);
  // The bytes of a grid of `cells` cells holding `listings` box entries.
  static size_t BytesFor(int64_t cells, int64_t listings);

  // Builds the grid of Plan(boxes, max_bytes) once over `boxes` (at least
  // one); each cell lists the boxes whose footprint, widened by kSlackM,
  // touches it.
  explicit BoxGrid(const std::vector<Box>& boxes, size_t max_bytes = kDefaultMaxBytes);

  // The distance along the horizontal unit `direction` (its z must be 0)
  // from `origin` to the first box, or `max_range` when none is hit within
  // it: exactly the minimum over every box of RayBoxDistance(origin,
  // direction, box, max_range), bit for bit. Thread-safe (read-only).
  double CastHorizontal(const Vec3& origin, const Vec3& direction, double max_range) const;

  // A sonar fan's rays in groups of `group` consecutive rays (>= 1; a
  // zone's), all from `origin`: each group's smallest distance, and the
  // first of its rays at that distance, are those of CastHorizontal(origin,
  // directions[j], max_range) for its rays one by one, bit for bit; no ray
  // of the group is given a distance below that smallest one (a ray is
  // followed only while it could still come nearer than it). From an
  // origin over the grid a group of up to kMaxWedgeRays rays is walked
  // together, slice by slice, each box tested against all of them at once.
  void CastHorizontalFan(const Vec3& origin, const Vec3* directions, int count, int group,
                         double max_range, double* distances) const;

  // Calls visit(i) once for every box i whose footprint overlaps `query`'s
  // (its z is not looked at) and perhaps for some within kSlackM of it or in
  // the same cells. Stops at, and returns, the first true visit() gives
  // (false when none does). For callers that test each box exactly.
  template <typename Visit>
  bool AnyNear(const Box& query, Visit&& visit) const {
    const int ix0 = CellX(query.min.x()), ix1 = CellX(query.max.x());
    const int iy0 = CellY(query.min.y()), iy1 = CellY(query.max.y());
    for (int iy = iy0; iy <= iy1; ++iy) {
      for (int ix = ix0; ix <= ix1; ++ix) {
        const int c = iy * nx_ + ix;
        for (int k = start_[c]; k < start_[c + 1]; ++k) {
          // A box is visited in the first of the query's cells it is
          // listed in.
          const FirstCell& first = item_first_[k];
          if (std::max(ix0, first.ix) != ix || std::max(iy0, first.iy) != iy) continue;
          if (visit(items_[k])) return true;
        }
      }
    }
    return false;
  }

  double cell_m() const { return cell_; }
  int cells() const { return nx_ * ny_; }
  // Box entries over all cells, and the bytes the grid's arrays take (its
  // Plan's figures).
  int64_t listings() const { return static_cast<int64_t>(items_.size()); }
  size_t memory_bytes() const { return BytesFor(cells(), listings()); }

  static constexpr double kSlackM = 1e-3;
  static constexpr double kMinCellM = 2.0;
  static constexpr double kMaxCellM = 50.0;
  static constexpr int kMaxCells = 1 << 20;
  static constexpr int kMaxWedgeRays = 8;

 private:
  // The cell of n along an axis holding v, from the grid's corner `origin`
  // on it, clamped to the grid (truncation is the floor there; NaN gives 0).
  static int CellIndex(double v, double origin, double inv_cell, int n) {
    const double f = (v - origin) * inv_cell;
    if (!(f >= 1.0)) return 0;
    return f >= n - 1 ? n - 1 : static_cast<int>(f);
  }
  // The cell column / row holding x / y.
  int CellX(double x) const { return CellIndex(x, x0_, inv_cell_, nx_); }
  int CellY(double y) const { return CellIndex(y, y0_, inv_cell_, ny_); }
  // Whether p's footprint lies over the grid.
  bool Covers(const Vec3& p) const;
  // One group of CastHorizontalFan from an origin over the grid, walked
  // together through the columns (or the rows) the group's rays cross, in
  // order, until none of its rays can come nearer than its nearest hit.
  // False, with nothing written, when the group does not suit it: more than
  // kMaxWedgeRays rays, a ray (almost) along an axis, or no axis along which
  // every ray moves the same way. CastWedgeOf is it with kLanes >= count.
  bool CastWedge(const Vec3& origin, const Vec3* directions, int count, double max_range,
                 double* distances) const;
  template <int kLanes>
  bool CastWedgeOf(const Vec3& origin, const Vec3* directions, int count, double max_range,
                   double* distances) const;
  // The ray's walk from cell (ix, iy), which holds its first point over
  // the grid, up to t_out (where it leaves the grid or its range ends):
  // the nearest hit, or max_range.
  double Walk(const Vec3& origin, const Vec3& direction, int ix, int iy, double t_out,
              double max_range) const;

  double x0_ = 0, y0_ = 0, cell_ = 1, inv_cell_ = 1;
  int nx_ = 1, ny_ = 1;
  // Cell (ix, iy) = c = iy * nx_ + ix lists items_[start_[c] .. start_[c + 1]).
  std::vector<int> start_;
  std::vector<int> items_;
  std::vector<Box> item_boxes_;  // box items_[k], kept in the cells' order for the rays
  struct FirstCell {
    int ix, iy;
  };
  std::vector<FirstCell> item_first_;  // the first cell box items_[k] is listed in
};

}  // namespace auvhunt::geometry

#endif  // AUVHUNT_GEOMETRY_BOX_GRID_H_

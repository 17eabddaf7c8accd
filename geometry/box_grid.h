// A uniform grid over the boxes' horizontal footprints, for the sonar's
// horizontal rays: a ray visits the cells it crosses in order (Amanatides &
// Woo's traversal) and stops at the first cell past which no box can be hit
// sooner, so its cost grows with the boxes along it, not with all of them.
#ifndef AUVHUNT_GEOMETRY_BOX_GRID_H_
#define AUVHUNT_GEOMETRY_BOX_GRID_H_

#include <vector>

#include "geometry/box.h"

namespace auvhunt::geometry {

class BoxGrid {
 public:
  // Builds the grid once over `boxes` (at least one). Cells are square,
  // about one box spacing on a side (kMinCellM to kMaxCellM, larger when
  // needed to keep about kMaxCells of them); each lists the boxes whose
  // footprint, widened by kSlackM, touches it.
  explicit BoxGrid(const std::vector<Box>& boxes);

  // The distance along the horizontal unit `direction` (its z must be 0)
  // from `origin` to the first box, or `max_range` when none is hit within
  // it: exactly the minimum over every box of RayBoxDistance(origin,
  // direction, box, max_range), bit for bit. Thread-safe (read-only).
  double CastHorizontal(const Vec3& origin, const Vec3& direction, double max_range) const;

  double cell_m() const { return cell_; }
  int cells() const { return nx_ * ny_; }

  static constexpr double kSlackM = 1e-3;
  static constexpr double kMinCellM = 2.0;
  static constexpr double kMaxCellM = 50.0;
  static constexpr int kMaxCells = 1 << 20;

 private:
  std::vector<Box> boxes_;
  double x0_ = 0, y0_ = 0, cell_ = 1;
  int nx_ = 1, ny_ = 1;
  // Cell (ix, iy) = c = iy * nx_ + ix lists items_[start_[c] .. start_[c + 1]).
  std::vector<int> start_;
  std::vector<int> items_;
};

}  // namespace auvhunt::geometry

#endif  // AUVHUNT_GEOMETRY_BOX_GRID_H_

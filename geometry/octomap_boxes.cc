#include "geometry/octomap_boxes.h"

#include <algorithm>
#include <fstream>
#include <tuple>

#include "absl/strings/str_cat.h"
#include "common/file_guard.h"
#include "octomap/OcTree.h"

namespace auvhunt::geometry {

absl::StatusOr<std::vector<Box>> OctomapToBoxes(const std::string& path,
                                                const OctomapBoxOptions& options) {
  if (absl::Status s = CheckRegularFile(path, options.max_map_bytes, "binary OctoMap"); !s.ok()) {
    return s;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::NotFoundError(absl::StrCat("cannot open \"", path, "\""));
  octomap::OcTree tree(0.1);
  if (!tree.readBinary(in) || tree.size() == 0) {
    return absl::InvalidArgumentError(absl::StrCat("\"", path, "\" is not a binary OctoMap"));
  }
  // Occupied leaves as (x, y, size, z) corners, so that a column's leaves
  // sort next to each other from the bottom up.
  std::vector<std::tuple<double, double, double, double>> leaves;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const double size = it.getSize();
    const octomap::point3d c = it.getCoordinate();
    leaves.emplace_back(c.x() - 0.5 * size, c.y() - 0.5 * size, size, c.z() - 0.5 * size);
  }
  if (leaves.empty()) {
    return absl::InvalidArgumentError(absl::StrCat("\"", path, "\" has no occupied cell"));
  }
  std::sort(leaves.begin(), leaves.end());
  std::vector<Box> boxes;
  for (const auto& [x, y, size, z] : leaves) {
    if (!boxes.empty()) {
      Box& last = boxes.back();
      const double tol = 1e-6 * size;
      if (std::abs(last.min.x() - x) < tol && std::abs(last.min.y() - y) < tol &&
          std::abs(last.max.x() - last.min.x() - size) < tol && std::abs(last.max.z() - z) < tol) {
        last.max.z() = z + size;  // the next leaf up the same column
        continue;
      }
    }
    boxes.push_back(Box{Vec3(x, y, z), Vec3(x + size, y + size, z + size)});
    if (static_cast<int>(boxes.size()) > options.max_boxes) {
      return absl::ResourceExhaustedError(
          absl::StrCat("\"", path, "\": more than ", options.max_boxes,
                       " boxes after merging columns (the layout limit; a coarser map would do)"));
    }
  }
  return boxes;
}

Layout LayoutWithBoxes(const Layout& base, const std::vector<Box>& boxes) {
  Layout layout = base;
  layout.octomap.reset();
  layout.obstacles.clear();
  const Box& v = layout.volume;
  for (const Box& b : boxes) {
    if ((b.max.array() <= v.min.array()).any() || (b.min.array() >= v.max.array()).any()) continue;
    ObstacleSpec o;
    o.box = b;
    layout.obstacles.push_back(o);
  }
  return layout;
}

}  // namespace auvhunt::geometry

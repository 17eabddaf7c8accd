// A binary OctoMap (.bt) as box obstacles: its occupied leaves, those
// stacked in a column merged into one box, so a map can be used where boxes
// are (the exact and bullet back-ends, moving obstacles beside it, a
// layout file another program reads).
#ifndef AUVHUNT_GEOMETRY_OCTOMAP_BOXES_H_
#define AUVHUNT_GEOMETRY_OCTOMAP_BOXES_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "geometry/box.h"
#include "geometry/layout.h"

namespace auvhunt::geometry {

struct OctomapBoxOptions {
  // More boxes than this (after merging) is RESOURCE_EXHAUSTED: the layout
  // rules' obstacle limit.
  int max_boxes = LayoutLimits{}.max_obstacles;
  // The map is read only when it is a regular file of at most this size.
  uint64_t max_map_bytes = 512ull << 20;
};

// The occupied leaves of the map in `path`, each an axis-aligned box of its
// size; leaves of one size over the same (x, y) cell that touch in z become
// one box. Sorted by their lower corners' (x, y), then size, then z. The
// limit counts every box, also those a layout's volume will drop. NOT_FOUND when the file
// cannot be read, INVALID_ARGUMENT when it is not a binary OctoMap (or has
// nothing occupied), RESOURCE_EXHAUSTED over options.max_boxes.
absl::StatusOr<std::vector<Box>> OctomapToBoxes(const std::string& path,
                                                const OctomapBoxOptions& options = {});

// `base` with `boxes` as its obstacles (and no octomap): the boxes that do
// not overlap the volume dropped. The result is to be checked with
// ParseLayout(LayoutToJson(...)), which names any start that lies inside one.
Layout LayoutWithBoxes(const Layout& base, const std::vector<Box>& boxes);

}  // namespace auvhunt::geometry

#endif  // AUVHUNT_GEOMETRY_OCTOMAP_BOXES_H_

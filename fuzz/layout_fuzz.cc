// libFuzzer harness: the layout parser. Any bytes must parse or fail with a
// Status (never crash, hang or leak); a layout that parses must print to
// JSON that parses again to the same JSON, its octree cost must count, and
// its box grid's plan must keep within the grid's budget (or one cell).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "geometry/box_grid.h"
#include "geometry/layout.h"
#include "geometry/world.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  auto layout = auvhunt::geometry::ParseLayout(text);
  if (!layout.ok()) return 0;
  const std::string json = auvhunt::geometry::LayoutToJson(*layout);
  auto again = auvhunt::geometry::ParseLayout(json);
  if (!again.ok() || auvhunt::geometry::LayoutToJson(*again) != json) __builtin_trap();
  if (auvhunt::geometry::OctreeSurfacePoints(*layout, 1.0) < 0) __builtin_trap();
  if (!layout->obstacles.empty()) {
    std::vector<auvhunt::geometry::Box> boxes;
    for (const auto& o : layout->obstacles) boxes.push_back(o.box);
    using auvhunt::geometry::BoxGrid;
    const auto plan = BoxGrid::Plan(boxes);
    if (plan.bytes > BoxGrid::kDefaultMaxBytes && plan.nx * plan.ny > 1) __builtin_trap();
    if (plan.listings < static_cast<int64_t>(boxes.size())) __builtin_trap();
  }
  return 0;
}

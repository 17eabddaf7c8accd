// libFuzzer harness: the layout parser. Any bytes must parse or fail with a
// Status (never crash, hang or leak); a layout that parses must print to
// JSON that parses again to the same JSON, and its octree cost must count.
#include <cstddef>
#include <cstdint>
#include <string>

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
  return 0;
}

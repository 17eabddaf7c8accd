// A hostile layout for the geometry budgets: 4096 thin slabs over the whole
// footprint of a 10 km volume, below six hunters. Its box grid at the
// spacing rule's 50 m cells would take ~10 GB from a request of ~300 KB.
#ifndef AUVHUNT_TESTS_SERVER_SLAB_LAYOUT_H_
#define AUVHUNT_TESTS_SERVER_SLAB_LAYOUT_H_

#include <string>

namespace auvhunt::testing {

inline std::string FullFootprintSlabsJson() {
  std::string json = R"({"volume": {"min": [0, 0, 0], "max": [10000, 10000, 400]},
    "hunters": [[50, 55, 365], [150, 100, 300], [400, 200, 290], [400, 400, 250],
                [430, 330, 330], [420, 220, 250]],
    "evader": {"start": [350, 55, 265], "goal": [9000, 9000, 375]}, "obstacles": [)";
  for (int i = 0; i < 4096; ++i) {
    const double z = 0.05 * i;
    json += std::string(i ? "," : "") + "{\"box\": {\"min\": [0, 0, " + std::to_string(z) +
            "], \"max\": [10000, 10000, " + std::to_string(z + 0.01) + "]}}";
  }
  return json + "]}";
}

}  // namespace auvhunt::testing

#endif  // AUVHUNT_TESTS_SERVER_SLAB_LAYOUT_H_

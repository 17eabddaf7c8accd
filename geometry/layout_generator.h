// Generated layouts (docs/layouts.md#generated-layouts): random but
// reproducible scenarios of the paper's kind, the same on every machine for a
// given seed, each within a reach-ratio bound (geometry/reach_ratio.h).
#ifndef AUVHUNT_GEOMETRY_LAYOUT_GENERATOR_H_
#define AUVHUNT_GEOMETRY_LAYOUT_GENERATOR_H_

#include <cstdint>
#include <string>

#include "absl/status/statusor.h"
#include "geometry/layout.h"
#include "geometry/reach_ratio.h"

namespace auvhunt::geometry {

// What to generate. Defaults follow docs/layouts.md#generated-layouts.
struct LayoutGeneratorConfig {
  int hunters = 6;                // in [1, 64]
  int obstacles = 6;              // `rect` obstacles, in [0, 64]
  double max_reach_ratio = 0.45;  // accept a layout only at or below this ratio, (0, 1]
  std::string current;            // "" = still water, else a current preset (0.5 m/s)
  int max_tries = 10000;          // whole layouts drawn before giving up, >= 1
};

// A generated layout with its reach ratio and the number of layouts drawn.
struct GeneratedLayout {
  Layout layout;
  ReachReport reach;
  int tries = 0;
};

// INVALID_ARGUMENT naming the field when `config` is out of range.
absl::Status ValidateGeneratorConfig(const LayoutGeneratorConfig& config);

// The layout of `seed`. The RNG is std::mt19937_64 seeded with `seed`, its
// doubles (x >> 11)·2⁻⁵³. One try draws, in this order:
//   the evader start in [150, 350]² × [60, 140] (its z drawn first, then y,
//     then x, as for every point below);
//   its goal: a face (−x, +x, −y, +y), a position along it in [50, 450] and a
//     depth in [40, 160], 5 m outside the face, redrawn until >= 230 m
//     (horizontally) from the start;
//   each hunter in [20, 480]² × [30, 170] (z, y, x), redrawn until >= 120 m
//     (horizontally) from the evader and >= 40 m (3D) from the earlier ones;
//   each obstacle W(X, Y, H, Θ), X, Y in [60, 440], H in [40, 80], Θ in
//     [0.3, 0.7], redrawn until its centre is >= 60 m from the evader, >= 50 m
//     from every hunter and >= 70 m from the earlier centres (horizontally);
// each redraw at most 1000 times before the try is abandoned. A try is kept
// when the layout passes ParseLayout and its reach ratio is at most
// max_reach_ratio. After max_tries tries: RESOURCE_EXHAUSTED naming
// max_reach_ratio. The layout is named "gen-SEED-reach-R" (R to 3 decimals).
absl::StatusOr<GeneratedLayout> GenerateLayout(uint64_t seed,
                                               const LayoutGeneratorConfig& config = {});

}  // namespace auvhunt::geometry

#endif  // AUVHUNT_GEOMETRY_LAYOUT_GENERATOR_H_

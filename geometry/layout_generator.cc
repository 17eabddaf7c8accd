#include "geometry/layout_generator.h"

#include <cmath>
#include <random>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace auvhunt::geometry {
namespace {

constexpr int kMaxRedraws = 1000;

// Uniform doubles made the same way by every standard library
// (docs/layouts.md#generated-layouts).
class PortableUniform {
 public:
  explicit PortableUniform(uint64_t seed) : engine_(seed) {}
  // In [0, 1).
  double Next() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  // In [lo, hi).
  double Between(double lo, double hi) { return lo + (hi - lo) * Next(); }

 private:
  std::mt19937_64 engine_;
};

double Horizontal(const Vec3& a, const Vec3& b) { return std::hypot(a.x() - b.x(), a.y() - b.y()); }

// A point uniform in the box [x] × [y] × [z], drawn z first, then y, then x:
// the order the first generated sets were made in (a compiler was left to
// order the three draws as constructor arguments, and gcc's is right to left;
// clang's is not, which a sanitizer build showed).
Vec3 DrawPoint(PortableUniform& rng, std::pair<double, double> x, std::pair<double, double> y,
               std::pair<double, double> z) {
  const double pz = rng.Between(z.first, z.second);
  const double py = rng.Between(y.first, y.second);
  const double px = rng.Between(x.first, x.second);
  return Vec3(px, py, pz);
}

// One try of the sampling order GenerateLayout documents; false when a redraw
// limit was hit.
bool DrawLayout(PortableUniform& rng, const LayoutGeneratorConfig& config, Layout* layout) {
  EvaderSpec& evader = layout->evader;
  evader.start = DrawPoint(rng, {150, 350}, {150, 350}, {60, 140});

  bool placed = false;
  for (int k = 0; k < kMaxRedraws && !placed; ++k) {
    const int face = static_cast<int>(rng.Next() * 4.0);
    const double along = rng.Between(50, 450);
    const double depth = rng.Between(40, 160);
    const double lo = layout->volume.min.x() - 5.0;
    const double hi = layout->volume.max.x() + 5.0;
    switch (face) {
      case 0:
        evader.goal = Vec3(lo, along, depth);
        break;
      case 1:
        evader.goal = Vec3(hi, along, depth);
        break;
      case 2:
        evader.goal = Vec3(along, layout->volume.min.y() - 5.0, depth);
        break;
      default:
        evader.goal = Vec3(along, layout->volume.max.y() + 5.0, depth);
        break;
    }
    placed = Horizontal(evader.goal, evader.start) >= 230.0;
  }
  if (!placed) return false;

  layout->hunters.clear();
  for (int i = 0; i < config.hunters; ++i) {
    placed = false;
    for (int k = 0; k < kMaxRedraws && !placed; ++k) {
      const Vec3 p = DrawPoint(rng, {20, 480}, {20, 480}, {30, 170});
      placed = Horizontal(p, evader.start) >= 120.0;
      for (const auto& h : layout->hunters) placed = placed && (h.pos - p).norm() >= 40.0;
      if (placed) layout->hunters.push_back(HunterStart{p, std::nullopt});
    }
    if (!placed) return false;
  }

  layout->obstacles.clear();
  for (int j = 0; j < config.obstacles; ++j) {
    placed = false;
    for (int k = 0; k < kMaxRedraws && !placed; ++k) {
      ObstacleSpec o;
      o.from_rect = true;
      o.rect[0] = rng.Between(60, 440);
      o.rect[1] = rng.Between(60, 440);
      o.rect[2] = rng.Between(40, 80);
      o.rect[3] = rng.Between(0.3, 0.7);
      const Vec3 centre(o.rect[0], o.rect[1], 0.0);
      placed = Horizontal(centre, evader.start) >= 60.0;
      for (const auto& h : layout->hunters) placed = placed && Horizontal(centre, h.pos) >= 50.0;
      for (const auto& other : layout->obstacles) {
        placed = placed && Horizontal(centre, Vec3(other.rect[0], other.rect[1], 0.0)) >= 70.0;
      }
      if (placed) {
        o.box = RectToBox(o.rect[0], o.rect[1], o.rect[2], o.rect[3], layout->volume);
        layout->obstacles.push_back(o);
      }
    }
    if (!placed) return false;
  }
  return true;
}

}  // namespace

absl::Status ValidateGeneratorConfig(const LayoutGeneratorConfig& config) {
  if (config.hunters < 1 || config.hunters > 64) {
    return absl::InvalidArgumentError(
        absl::StrCat("hunters: must be in [1, 64], got ", config.hunters));
  }
  if (config.obstacles < 0 || config.obstacles > 64) {
    return absl::InvalidArgumentError(
        absl::StrCat("obstacles: must be in [0, 64], got ", config.obstacles));
  }
  if (!(config.max_reach_ratio > 0 && config.max_reach_ratio <= 1)) {
    return absl::InvalidArgumentError(
        absl::StrCat("max_reach_ratio: must be in (0, 1], got ", config.max_reach_ratio));
  }
  if (!config.current.empty() && config.current != "paper_current" &&
      config.current != "uniform_all" && config.current != "shear") {
    return absl::InvalidArgumentError(absl::StrCat("current: unknown preset \"", config.current,
                                                   "\" (paper_current, uniform_all, shear)"));
  }
  if (config.max_tries < 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("max_tries: must be >= 1, got ", config.max_tries));
  }
  return absl::OkStatus();
}

absl::StatusOr<GeneratedLayout> GenerateLayout(uint64_t seed, const LayoutGeneratorConfig& config) {
  if (absl::Status s = ValidateGeneratorConfig(config); !s.ok()) return s;
  PortableUniform rng(seed);
  double best_ratio = 1.0;
  for (int attempt = 1; attempt <= config.max_tries; ++attempt) {
    Layout layout;  // volume 0–500 × 0–500 × 0–200, max_steps 500, default capture rule
    if (!config.current.empty()) {
      CurrentSpec current;
      current.speed = 0.5;
      current.preset = config.current;
      layout.current = current;
    }
    if (!DrawLayout(rng, config, &layout)) continue;
    const ReachReport reach = ComputeReachRatio(layout);
    best_ratio = std::min(best_ratio, reach.ratio);
    if (reach.ratio > config.max_reach_ratio) continue;
    layout.name = absl::StrFormat("gen-%d-reach-%.3f", seed, reach.ratio);
    auto parsed = ParseLayout(LayoutToJson(layout));
    if (!parsed.ok()) continue;
    return GeneratedLayout{*std::move(parsed), reach, attempt};
  }
  return absl::ResourceExhaustedError(absl::StrFormat(
      "max_reach_ratio: no layout of seed %d at or below %g in %d tries (the lowest ratio drawn "
      "was %.3f)",
      seed, config.max_reach_ratio, config.max_tries, best_ratio));
}

}  // namespace auvhunt::geometry

#include "geometry/obstacle_field.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "absl/strings/str_cat.h"

namespace auvhunt::geometry {
namespace {

double Uniform(std::mt19937_64& rng, double lo, double hi) {
  const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53;
  return lo + (hi - lo) * u;
}

double HorizontalDistance(const Box& b, const Vec3& p) {
  const double dx = std::max({b.min.x() - p.x(), 0.0, p.x() - b.max.x()});
  const double dy = std::max({b.min.y() - p.y(), 0.0, p.y() - b.max.y()});
  return std::hypot(dx, dy);
}

}  // namespace

absl::StatusOr<Layout> AddObstacleField(Layout base, const ObstacleFieldConfig& config,
                                        uint64_t seed) {
  const int limit = LayoutLimits{}.max_obstacles;
  const int own = static_cast<int>(base.obstacles.size());
  if (config.count < 0 || config.count + own > limit) {
    return absl::InvalidArgumentError(absl::StrCat("count: must be in [0, ", limit - own,
                                                   "] (the layout has ", own,
                                                   " obstacles of at most ", limit, ")"));
  }
  if (!(config.width_m > 0) || !std::isfinite(config.width_m)) {
    return absl::InvalidArgumentError("width_m: must be > 0");
  }
  if (!(config.length_m >= config.width_m) || !std::isfinite(config.length_m)) {
    return absl::InvalidArgumentError("length_m: must be >= width_m");
  }
  if (!(config.clearance_m >= 0) || !std::isfinite(config.clearance_m)) {
    return absl::InvalidArgumentError("clearance_m: must be >= 0");
  }
  std::vector<Vec3> keep_clear;
  for (const auto& h : base.hunters) keep_clear.push_back(h.pos);
  keep_clear.push_back(base.evader.start);
  keep_clear.push_back(base.evader.goal);
  const Box& v = base.volume;
  std::mt19937_64 rng(seed);
  for (int k = 0; k < config.count; ++k) {
    bool placed = false;
    for (int attempt = 0; attempt < 1000 && !placed; ++attempt) {
      const bool along_x = Uniform(rng, 0.0, 1.0) < 0.5;
      const double hx = 0.5 * (along_x ? config.length_m : config.width_m);
      const double hy = 0.5 * (along_x ? config.width_m : config.length_m);
      const double y = Uniform(rng, v.min.y() + hy, v.max.y() - hy);
      const double x = Uniform(rng, v.min.x() + hx, v.max.x() - hx);
      ObstacleSpec o;
      o.box = Box{{x - hx, y - hy, v.min.z()}, {x + hx, y + hy, v.max.z()}};
      placed = true;
      for (const Vec3& p : keep_clear) {
        if (HorizontalDistance(o.box, p) < config.clearance_m) placed = false;
      }
      if (placed) base.obstacles.push_back(o);
    }
    if (!placed) {
      return absl::ResourceExhaustedError(
          absl::StrCat("count: box ", k, " found no place clear of the starts in 1000 draws"));
    }
  }
  return base;
}

}  // namespace auvhunt::geometry

// An episode's difficulty: the named changes a capture curriculum makes to an
// episode (docs/model.md#curriculum). The default changes nothing: the
// scenario's own capture rule, starts and evader speed. Plain data;
// Validate() before use.
#ifndef AUVHUNT_SIM_DIFFICULTY_H_
#define AUVHUNT_SIM_DIFFICULTY_H_

#include <optional>

#include "absl/status/status.h"
#include "geometry/layout.h"

namespace auvhunt::sim {

struct Difficulty {
  // The k hunters nearest the evader must meet the rule (the gap, the depth
  // rule and the team potential are taken over those k; below 3 there is no
  // gap rule); 0 = every hunter.
  int hunters_required = 0;
  std::optional<double> capture_radius_m;  // unset = the layout's
  // The largest bearing gap (deg, in (0, 360]); unset = the layout's. With
  // gap_rule false there is no gap condition.
  std::optional<double> max_gap_deg;
  bool gap_rule = true;
  // Each hunter's horizontal offset from the evader's start is scaled by this
  // (depth unchanged), then moved back out along that line until it is clear
  // of obstacles and other hunters, inside the volume. In (0, 1].
  double start_scale = 1.0;
  double evader_speed_scale = 1.0;  // the evader's speed is scaled by this, in (0, 1]

  // True when it changes nothing.
  bool IsDefault() const;
  // INVALID_ARGUMENT naming the field (hunters_required, capture_radius_m, ...).
  absl::Status Validate() const;
};

// The capture rule of `layout_rule` under `difficulty` (its hunters_required
// goes beside it, to IsCaptured and TeamPotential).
geometry::CaptureSpec ApplyDifficulty(const geometry::CaptureSpec& layout_rule,
                                      const Difficulty& difficulty);

}  // namespace auvhunt::sim

#endif  // AUVHUNT_SIM_DIFFICULTY_H_

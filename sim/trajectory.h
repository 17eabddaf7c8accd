// Trajectory files (format auvhunt.trajectory.v1), read by the plotting tool
// and the viewer (auvhunt view): the layout, its obstacles as boxes, the
// sonar fan, the outcome and one frame per step with the vehicles' states,
// every hunter's sonar zones, its information ages and the step's reward
// terms (docs/viewer.md). Files written before the last three existed lack
// them, and readers must accept that.
#ifndef AUVHUNT_SIM_TRAJECTORY_H_
#define AUVHUNT_SIM_TRAJECTORY_H_

#include <string>

#include "absl/status/status.h"
#include "geometry/layout.h"
#include "sim/local_batched_env.h"

namespace auvhunt::sim {

// The JSON text of a recorded episode run under `episode_config` (its
// decision step, and its reward preset, which the viewer compares across
// panels).
std::string TrajectoryToJson(const geometry::Layout& layout, const RecordedEpisode& episode,
                             const EpisodeConfig& episode_config);

// Writes it to `path` atomically (temporary file + rename).
absl::Status WriteTrajectoryFile(const std::string& path, const geometry::Layout& layout,
                                 const RecordedEpisode& episode,
                                 const EpisodeConfig& episode_config);

}  // namespace auvhunt::sim

#endif  // AUVHUNT_SIM_TRAJECTORY_H_

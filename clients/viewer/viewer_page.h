// `auvhunt view`'s pages: trajectory files (sim/trajectory.h) checked and
// embedded, with the viewer's script, in one self-contained HTML file that
// opens from disk with no server and no network (docs/viewer.md).
#ifndef AUVHUNT_CLIENTS_VIEWER_VIEWER_PAGE_H_
#define AUVHUNT_CLIENTS_VIEWER_VIEWER_PAGE_H_

#include <string>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace auvhunt::viewer {

// The most trajectories one page plays side by side (each panel holds a
// WebGL context, and browsers keep about sixteen).
inline constexpr int kMaxPanels = 8;
// The largest trajectory file read (a full 500-step episode is ~1 MB).
inline constexpr size_t kMaxTrajectoryBytes = size_t{256} << 20;

// One panel of a page.
struct ViewerPanel {
  std::string label;            // shown above the panel
  std::string source;           // where the trajectory came from, for messages
  std::string trajectory_json;  // the trajectory file's text
};

// Page-wide choices.
struct ViewerPageOptions {
  std::string title;  // the page's heading; empty = "auvhunt episode viewer"
};

// INVALID_ARGUMENT, starting with `source`, when `text` is not a trajectory
// the viewer can show: not JSON (a truncated file), not an
// auvhunt.trajectory.v1 file, no frames, or a frame whose hunters or evader
// are not numbers (naming the field, e.g. "frames[12].hunters[3]").
absl::Status CheckTrajectory(std::string_view text, const std::string& source);

// Reads and checks a trajectory file; `label` empty = the file's name
// without its folder and extension. NOT_FOUND for a missing file,
// INVALID_ARGUMENT for a folder, an oversized file or CheckTrajectory's
// reasons.
absl::StatusOr<ViewerPanel> ReadTrajectoryPanel(const std::string& path, std::string label);

// The page showing `panels` (1 to kMaxPanels) side by side under one
// timeline. Trajectories of different layouts or episode seeds are allowed;
// the page then says so above the panels. INVALID_ARGUMENT for no panels, too
// many or one that fails CheckTrajectory.
absl::StatusOr<std::string> BuildViewerPage(const std::vector<ViewerPanel>& panels,
                                            const ViewerPageOptions& options = {});

}  // namespace auvhunt::viewer

#endif  // AUVHUNT_CLIENTS_VIEWER_VIEWER_PAGE_H_

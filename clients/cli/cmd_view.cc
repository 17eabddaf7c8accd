// `auvhunt view`: one self-contained HTML page that replays trajectory files
// in 3D, several side by side under one timeline (clients/viewer).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "clients/cli/commands.h"
#include "clients/viewer/viewer_page.h"
#include "common/atomic_file.h"

namespace auvhunt::cli {
namespace {

struct ViewFlags {
  std::vector<std::string> trajectories;
  std::vector<std::string> labels;
  std::string out;
  std::string title;
};

int RunView(const ViewFlags& flags) {
  if (!flags.labels.empty() && flags.labels.size() != flags.trajectories.size()) {
    std::fprintf(stderr, "auvhunt view: --label: %zu labels for %zu trajectories (give one each)\n",
                 flags.labels.size(), flags.trajectories.size());
    return 2;
  }
  std::vector<viewer::ViewerPanel> panels;
  for (size_t i = 0; i < flags.trajectories.size(); ++i) {
    auto panel = viewer::ReadTrajectoryPanel(flags.trajectories[i],
                                             flags.labels.empty() ? "" : flags.labels[i]);
    if (!panel.ok()) {
      std::fprintf(stderr, "auvhunt view: %s\n", std::string(panel.status().message()).c_str());
      return 1;
    }
    panels.push_back(*std::move(panel));
  }
  auto page = viewer::BuildViewerPage(panels, {flags.title});
  if (!page.ok()) {
    std::fprintf(stderr, "auvhunt view: %s\n", std::string(page.status().message()).c_str());
    return 1;
  }
  if (absl::Status s = WriteFileAtomically(flags.out, *page); !s.ok()) {
    std::fprintf(stderr, "auvhunt view: --out: %s\n", std::string(s.message()).c_str());
    return 1;
  }
  std::printf("wrote %s (%zu trajectories, %.1f MB): open it in a browser\n", flags.out.c_str(),
              panels.size(), static_cast<double>(page->size()) / (1 << 20));
  return 0;
}

}  // namespace

void AddViewCommand(CLI::App* app, int* exit_code) {
  auto flags = std::make_shared<ViewFlags>();
  auto* view = app->add_subcommand(
      "view",
      "Write a self-contained HTML page that replays trajectories in 3D (several side by side)");
  view->add_option("TRAJECTORY", flags->trajectories,
                   "trajectory files (run --trajectory-out, compare's trajectories/); 1 to 8")
      ->required();
  view->add_option("--out", flags->out, "the page to write (.html)")->required();
  view->add_option("--label", flags->labels,
                   "one label per trajectory, in order (default: each file's name)");
  view->add_option("--title", flags->title, "the page's heading");
  view->callback([=]() { *exit_code = RunView(*flags); });
}

}  // namespace auvhunt::cli

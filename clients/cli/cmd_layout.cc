// `auvhunt validate` and `auvhunt scenarios`.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>
#include <string>

#include "absl/strings/str_format.h"
#include "clients/cli/commands.h"
#include "clients/cli/env_stack.h"
#include "geometry/layout.h"
#include "geometry/reach_ratio.h"
#include "geometry/scenarios.h"
#include "geometry/world.h"

namespace auvhunt::cli {
namespace {

void PrintLayoutSummary(const geometry::Layout& layout) {
  std::printf(
      "%s: %zu hunters, %zu obstacles, volume (%g, %g, %g)-(%g, %g, %g), %s, "
      "max_steps %d\n",
      layout.name.c_str(), layout.hunters.size(), layout.obstacles.size(), layout.volume.min.x(),
      layout.volume.min.y(), layout.volume.min.z(), layout.volume.max.x(), layout.volume.max.y(),
      layout.volume.max.z(),
      layout.current
          ? absl::StrFormat("current %s %.2f m/s", layout.current->preset, layout.current->speed)
                .c_str()
          : "still water",
      layout.max_steps);
}

// The layout's difficulty index
// (docs/layouts.md#reach-ratio-how-hard-a-layout-is), with a warning at >= 1.
void PrintReachRatio(const geometry::Layout& layout) {
  const geometry::ReachReport reach = geometry::ComputeReachRatio(layout);
  if (reach.slowest_hunter < 0) return;
  std::printf(
      "  reach ratio %.3f: every hunter can reach the evader's unchased course by %.1f s "
      "(hunter %d last) of its %.1f s escape\n",
      reach.ratio, reach.hunter_times_s[reach.slowest_hunter], reach.slowest_hunter,
      reach.escape_time_s);
  if (reach.unreachable()) {
    std::printf("  warning: %s\n", geometry::kUnreachableWarning);
  }
}

}  // namespace

int ValidateLayoutFile(const std::string& file, bool quiet) {
  auto layout = geometry::LoadScenario(file);
  if (!layout.ok()) {
    std::fprintf(stderr, "invalid layout: %s\n", std::string(layout.status().message()).c_str());
    return 1;
  }
  auto world = geometry::World::Build(*layout);
  if (!world.ok()) {
    std::fprintf(stderr, "invalid layout: %s\n", std::string(world.status().message()).c_str());
    return 1;
  }
  if (!quiet) {
    PrintLayoutSummary(*layout);
    const geometry::WorldOptions& options = (*world)->options();
    if (!(*world)->has_octree()) {
      std::printf(
          "  octree: none (its surfaces would mark %lld cells at %.2f m, over the limit of %lld: "
          "octree sonar is refused); sonar backend: %s\n",
          static_cast<long long>(
              geometry::OctreeSurfacePoints(*layout, options.octree_resolution_m)),
          options.octree_resolution_m, static_cast<long long>(options.max_octree_points),
          geometry::SonarBackendName((*world)->default_sonar_backend()));
      std::printf("  %s\n", GeometryBytesText(**world).c_str());
      PrintReachRatio(*layout);
      std::printf("OK\n");
      return 0;
    }
    std::printf(
        "  octree: %zu occupied leaves at %.2f m, %.1f MB (%lld surface cells marked, limit "
        "%lld); sonar backend: %s\n",
        (*world)->octree_leaf_count(), options.octree_resolution_m,
        (*world)->octree_memory_bytes() / 1e6,
        static_cast<long long>(geometry::OctreeSurfacePoints(*layout, options.octree_resolution_m)),
        static_cast<long long>(options.max_octree_points),
        geometry::SonarBackendName((*world)->default_sonar_backend()));
    std::printf("  %s\n", GeometryBytesText(**world).c_str());
    PrintReachRatio(*layout);
    std::printf("OK\n");
  }
  return 0;
}

namespace {

int RunScenarios() {
  for (const auto& name : geometry::ListScenarios()) {
    auto layout = geometry::LoadScenario(name);
    if (!layout.ok()) {
      std::printf("%-16s INVALID: %s\n", name.c_str(),
                  std::string(layout.status().message()).c_str());
      continue;
    }
    std::printf("%-16s ", name.c_str());
    PrintLayoutSummary(*layout);
  }
  return 0;
}

}  // namespace

void AddLayoutCommands(CLI::App* app, int* exit_code) {
  auto* validate = app->add_subcommand(
      "validate", "Check a layout file (or shipped scenario name) and build its world");
  auto file = std::make_shared<std::string>();
  auto quiet = std::make_shared<bool>(false);
  validate->add_option("FILE", *file, "layout JSON file or scenario name")->required();
  validate->add_flag("-q,--quiet", *quiet, "print nothing on success");
  validate->callback([=]() { *exit_code = ValidateLayoutFile(*file, *quiet); });

  auto* scenarios = app->add_subcommand("scenarios", "List the shipped scenarios");
  scenarios->callback([=]() { *exit_code = RunScenarios(); });
}

}  // namespace auvhunt::cli

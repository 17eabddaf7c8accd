// `auvhunt layout from-octomap`: a binary OctoMap's occupied space as the
// box obstacles of a layout (docs/layouts.md, "Large layouts").
#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>
#include <string>

#include "clients/cli/commands.h"
#include "common/atomic_file.h"
#include "geometry/layout.h"
#include "geometry/octomap_boxes.h"
#include "geometry/scenarios.h"

namespace auvhunt::cli {
namespace {

struct FromOctomapFlags {
  std::string map;
  std::string base = "training";
  std::string out;
  bool quiet = false;
};

int RunFromOctomap(const FromOctomapFlags& flags) {
  auto fail = [](const std::string& field, const absl::Status& s) {
    std::fprintf(stderr, "auvhunt layout from-octomap: %s%s\n", field.c_str(),
                 std::string(s.message()).c_str());
    return 2;
  };
  auto base = geometry::LoadScenario(flags.base);
  if (!base.ok()) return fail("--base: ", base.status());
  auto boxes = geometry::OctomapToBoxes(flags.map);
  if (!boxes.ok()) return fail("MAP: ", boxes.status());
  const geometry::Layout layout = geometry::LayoutWithBoxes(*base, *boxes);
  const std::string json = geometry::LayoutToJson(layout);
  // The layout rules once more: a start inside the map's occupied space is
  // named (hunters[i] / evader.start), and nothing is written.
  if (auto checked = geometry::ParseLayout(json); !checked.ok()) return fail("", checked.status());
  if (absl::Status s = WriteFileAtomically(flags.out, json + "\n"); !s.ok()) {
    return fail("--out: ", s);
  }
  if (!flags.quiet) {
    std::printf("%s: %zu boxes from %s (%zu of them inside the volume), on %s's starts\n",
                flags.out.c_str(), boxes->size(), flags.map.c_str(), layout.obstacles.size(),
                layout.name.c_str());
  }
  return 0;
}

}  // namespace

void AddLayoutFromOctomapCommand(CLI::App* layout, int* exit_code) {
  auto flags = std::make_shared<FromOctomapFlags>();
  auto* cmd = layout->add_subcommand(
      "from-octomap",
      "Write a layout whose obstacles are a binary OctoMap's occupied cells as boxes (the cells "
      "of a column merged), on another layout's volume, starts and rules");
  cmd->add_option("MAP", flags->map, "the .bt map")->required();
  cmd->add_option("--base", flags->base,
                  "scenario or layout file whose volume, hunters, evader "
                  "and rules the new layout keeps")
      ->capture_default_str();
  cmd->add_option("--out", flags->out, "the layout file to write")->required();
  cmd->add_flag("-q,--quiet", flags->quiet, "print nothing on success");
  cmd->callback([=]() { *exit_code = RunFromOctomap(*flags); });
}

}  // namespace auvhunt::cli

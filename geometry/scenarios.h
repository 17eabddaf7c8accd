// The shipped scenarios (docs/model.md#world-and-obstacles) and name-or-file
// layout loading.
#ifndef AUVHUNT_GEOMETRY_SCENARIOS_H_
#define AUVHUNT_GEOMETRY_SCENARIOS_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "geometry/layout.h"

namespace auvhunt::geometry {

// Folder holding the shipped scenario files: $AUVHUNT_SCENARIO_DIR when set,
// else the source tree's scenarios/ folder.
std::string ScenarioDir();

// Names of the shipped scenarios (file names without .json), sorted.
std::vector<std::string> ListScenarios();

// Loads a shipped scenario by name, or a layout file by path (anything with
// a '/' or ending in .json). NOT_FOUND names the scenario and lists the
// known ones.
absl::StatusOr<Layout> LoadScenario(const std::string& name_or_file,
                                    const LayoutLimits& limits = {});

// Largest COUNT of a generated set "gen:SEED:COUNT".
inline constexpr int kMaxGeneratedSetSize = 10000;

// True for a generated set's name, "gen:..." (well formed or not).
bool IsGeneratedSetName(const std::string& name);

// The layouts a run's episodes cycle through (episode e uses layout e mod
// count, docs/layouts.md#sets-of-layouts):
//   "gen:SEED:COUNT"   layouts SEED … SEED+COUNT−1 of geometry/layout_generator.h
//                      with its defaults, 1 <= COUNT <= kMaxGeneratedSetSize;
//   a folder           its *.json files sorted by name (at least one);
//   anything else      one shipped scenario or layout file (LoadScenario).
// Every layout of a set shares the first one's volume, hunter count,
// max_steps and capture rule. INVALID_ARGUMENT / NOT_FOUND starting with
// "scenario" (a malformed name) or the offending file.
absl::StatusOr<std::vector<Layout>> LoadLayoutSet(const std::string& name_or_folder,
                                                  const LayoutLimits& limits = {});

}  // namespace auvhunt::geometry

#endif  // AUVHUNT_GEOMETRY_SCENARIOS_H_

// The shipped scenarios (SPEC §2) and name-or-file layout loading.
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

}  // namespace auvhunt::geometry

#endif  // AUVHUNT_GEOMETRY_SCENARIOS_H_

#include "geometry/scenarios.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"

namespace auvhunt::geometry {

std::string ScenarioDir() {
  if (const char* dir = std::getenv("AUVHUNT_SCENARIO_DIR"); dir != nullptr && *dir != '\0') {
    return dir;
  }
  return AUVHUNT_SCENARIO_DIR;
}

std::vector<std::string> ListScenarios() {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(ScenarioDir(), ec)) {
    if (entry.path().extension() == ".json") names.push_back(entry.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

absl::StatusOr<Layout> LoadScenario(const std::string& name_or_file, const LayoutLimits& limits) {
  const bool is_path =
      name_or_file.find('/') != std::string::npos ||
      (name_or_file.size() > 5 && name_or_file.compare(name_or_file.size() - 5, 5, ".json") == 0);
  if (is_path) return LoadLayoutFile(name_or_file, limits);
  const auto names = ListScenarios();
  if (std::find(names.begin(), names.end(), name_or_file) == names.end()) {
    return absl::NotFoundError(absl::StrCat(
        "scenario \"", name_or_file, "\" not found (known: ", absl::StrJoin(names, ", "), ")"));
  }
  return LoadLayoutFile(absl::StrCat(ScenarioDir(), "/", name_or_file, ".json"), limits);
}

}  // namespace auvhunt::geometry

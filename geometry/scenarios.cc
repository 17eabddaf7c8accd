#include "geometry/scenarios.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <limits>

#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "common/status_macros.h"
#include "geometry/layout_generator.h"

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

bool IsGeneratedSetName(const std::string& name) { return absl::StartsWith(name, "gen:"); }

namespace {

absl::StatusOr<std::vector<Layout>> LoadGeneratedSet(const std::string& name) {
  const std::vector<std::string> parts = absl::StrSplit(name, ':');
  uint64_t seed = 0;
  int count = 0;
  if (parts.size() != 3 || !absl::SimpleAtoi(parts[1], &seed) || parts[1].empty() ||
      parts[1][0] == '-' || parts[1][0] == '+' || !absl::SimpleAtoi(parts[2], &count)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "scenario: \"", name, "\" is not gen:SEED:COUNT (SEED >= 0 and COUNT integers)"));
  }
  if (count < 1 || count > kMaxGeneratedSetSize) {
    return absl::InvalidArgumentError(absl::StrCat(
        "scenario: \"", name, "\": COUNT must be in [1, ", kMaxGeneratedSetSize, "], got ", count));
  }
  if (seed > std::numeric_limits<uint64_t>::max() - static_cast<uint64_t>(count)) {
    return absl::InvalidArgumentError(
        absl::StrCat("scenario: \"", name, "\": SEED + COUNT overflows"));
  }
  std::vector<Layout> layouts;
  layouts.reserve(count);
  for (int k = 0; k < count; ++k) {
    auto generated = GenerateLayout(seed + k);
    if (!generated.ok()) {
      return absl::Status(generated.status().code(),
                          absl::StrCat("scenario: \"", name, "\": ", generated.status().message()));
    }
    layouts.push_back(std::move(generated->layout));
  }
  return layouts;
}

absl::StatusOr<std::vector<Layout>> LoadFolderSet(const std::string& folder,
                                                  const LayoutLimits& limits) {
  std::vector<std::string> files;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(folder, ec)) {
    if (entry.path().extension() == ".json") files.push_back(entry.path().string());
  }
  if (ec) {
    return absl::NotFoundError(
        absl::StrCat("scenario: cannot read folder \"", folder, "\": ", ec.message()));
  }
  if (files.empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat("scenario: folder \"", folder, "\" holds no *.json layout"));
  }
  std::sort(files.begin(), files.end());
  std::vector<Layout> layouts;
  for (const auto& file : files) {
    auto layout = LoadLayoutFile(file, limits);
    if (!layout.ok()) {
      return absl::Status(layout.status().code(),
                          absl::StrCat(file, ": ", layout.status().message()));
    }
    layouts.push_back(*std::move(layout));
  }
  return layouts;
}

// The first difference between `layout` and the set's first layout in what
// every episode of a batch must share, or "".
std::string SetMismatch(const Layout& first, const Layout& layout) {
  if (layout.volume.min != first.volume.min || layout.volume.max != first.volume.max) {
    return "volume";
  }
  if (layout.hunters.size() != first.hunters.size()) return "hunters (count)";
  if (layout.max_steps != first.max_steps) return "max_steps";
  const CaptureSpec& a = first.capture;
  const CaptureSpec& b = layout.capture;
  if (a.radius_m != b.radius_m || a.max_gap_deg != b.max_gap_deg ||
      a.depth_margin_m != b.depth_margin_m || a.gap_rule != b.gap_rule) {
    return "capture";
  }
  return "";
}

}  // namespace

absl::StatusOr<std::vector<Layout>> LoadLayoutSet(const std::string& name_or_folder,
                                                  const LayoutLimits& limits) {
  std::vector<Layout> layouts;
  if (IsGeneratedSetName(name_or_folder)) {
    ASSIGN_OR_RETURN(layouts, LoadGeneratedSet(name_or_folder));
  } else if (std::error_code ec; std::filesystem::is_directory(name_or_folder, ec)) {
    ASSIGN_OR_RETURN(layouts, LoadFolderSet(name_or_folder, limits));
  } else {
    ASSIGN_OR_RETURN(Layout layout, LoadScenario(name_or_folder, limits));
    layouts.push_back(std::move(layout));
  }
  for (size_t k = 1; k < layouts.size(); ++k) {
    const std::string field = SetMismatch(layouts[0], layouts[k]);
    if (!field.empty()) {
      return absl::InvalidArgumentError(
          absl::StrCat("scenario: ", layouts[k].name, " (layout ", k, " of \"", name_or_folder,
                       "\"): ", field, " differs from ", layouts[0].name,
                       "'s (every layout of a set must share volume, hunter "
                       "count, max_steps and capture rule)"));
    }
  }
  return layouts;
}

}  // namespace auvhunt::geometry

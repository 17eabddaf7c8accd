#include "clients/viewer/viewer_page.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "clients/viewer/viewer_bundle.h"
#include "common/status_macros.h"
#include "nlohmann/json.hpp"

namespace auvhunt::viewer {
namespace {

using nlohmann::json;

constexpr const char* kFormat = "auvhunt.trajectory.v1";

absl::Status Bad(const std::string& source, const std::string& what) {
  return absl::InvalidArgumentError(absl::StrCat(source, ": ", what));
}

bool IsNumbers(const json& a, size_t at_least) {
  if (!a.is_array() || a.size() < at_least) return false;
  for (size_t i = 0; i < at_least; ++i) {
    if (!a[i].is_number() || !std::isfinite(a[i].get<double>())) return false;
  }
  return true;
}

absl::StatusOr<json> ParseTrajectory(std::string_view text, const std::string& source) {
  if (text.find_first_not_of(" \t\r\n") == std::string_view::npos) {
    return Bad(source, "the file is empty");
  }
  json root;
  try {
    root = json::parse(text.begin(), text.end());
  } catch (const json::parse_error& e) {
    return Bad(source, absl::StrCat("not valid JSON (a truncated or damaged file?) at byte ",
                                    e.byte, " of ", text.size()));
  }
  if (!root.is_object() || !root.contains("format") || root["format"] != kFormat) {
    const std::string found =
        root.is_object() && root.contains("format") && root["format"].is_string()
            ? absl::StrCat("\"", root["format"].get<std::string>(), "\"")
            : "none";
    return Bad(source, absl::StrCat("not an auvhunt trajectory (format ", found, ", expected \"",
                                    kFormat, "\"; auvhunt run --trajectory-out writes one)"));
  }
  if (!root.contains("layout") || !root["layout"].is_object()) {
    return Bad(source, "layout: missing (the trajectory's world)");
  }
  if (!root.contains("frames") || !root["frames"].is_array()) return Bad(source, "frames: missing");
  const json& frames = root["frames"];
  if (frames.empty()) return Bad(source, "an empty trajectory: frames holds no step");
  size_t hunters = 0;
  for (size_t k = 0; k < frames.size(); ++k) {
    const std::string at = absl::StrCat("frames[", k, "]");
    const json& f = frames[k];
    if (!f.is_object() || !f.contains("hunters") || !f["hunters"].is_array() ||
        f["hunters"].empty()) {
      return Bad(source, absl::StrCat(at, ".hunters: missing or empty"));
    }
    if (k == 0) hunters = f["hunters"].size();
    if (f["hunters"].size() != hunters) {
      return Bad(source, absl::StrCat(at, ".hunters: ", f["hunters"].size(),
                                      " hunters where frames[0] has ", hunters));
    }
    for (size_t i = 0; i < hunters; ++i) {
      if (!IsNumbers(f["hunters"][i], 4)) {
        return Bad(source,
                   absl::StrCat(at, ".hunters[", i, "]: expected [x, y, z, heading, ...] numbers"));
      }
    }
    if (!f.contains("evader") || !IsNumbers(f["evader"], 3)) {
      return Bad(source, absl::StrCat(at, ".evader: expected [x, y, z] numbers"));
    }
  }
  return root;
}

std::string FileLabel(const std::string& path) {
  return std::filesystem::path(path).stem().string();
}

std::string EscapeHtml(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

// JSON inside <script>: every '<' (only ever inside strings) as \u003c, so
// no "</script>" or "<!--" can end the element early.
std::string ScriptSafe(const std::string& json_text) {
  std::string out;
  out.reserve(json_text.size());
  for (char c : json_text) {
    if (c == '<') {
      out += "\\u003c";
    } else {
      out += c;
    }
  }
  return out;
}

// What a reader should know before comparing the panels.
std::vector<std::string> PanelNotes(const json& panels) {
  std::vector<std::string> notes;
  std::set<std::string> layouts;
  std::set<std::string> seeds;
  std::vector<std::string> where;
  std::vector<std::string> which;
  for (const auto& p : panels) {
    const json& t = p["trajectory"];
    layouts.insert(t["layout"].dump());
    const std::string seed = t.contains("seed") ? t["seed"].dump() : "?";
    seeds.insert(seed);
    const std::string scenario = t.contains("scenario") && t["scenario"].is_string()
                                     ? t["scenario"].get<std::string>()
                                     : "?";
    where.push_back(absl::StrCat(p["label"].get<std::string>(), " on ", scenario));
    which.push_back(absl::StrCat(p["label"].get<std::string>(), " seed ", seed));
  }
  if (layouts.size() > 1) {
    notes.push_back(absl::StrCat(
        "These trajectories ran on different layouts: ", absl::StrJoin(where, "; "), "."));
  }
  if (seeds.size() > 1) {
    notes.push_back(
        absl::StrCat("These are different episodes (seeds): ", absl::StrJoin(which, "; "), "."));
  }
  return notes;
}

}  // namespace

absl::Status CheckTrajectory(std::string_view text, const std::string& source) {
  return ParseTrajectory(text, source).status();
}

absl::StatusOr<ViewerPanel> ReadTrajectoryPanel(const std::string& path, std::string label) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (!fs::exists(st)) return absl::NotFoundError(absl::StrCat(path, ": no such file"));
  if (!fs::is_regular_file(st)) return Bad(path, "not a regular file");
  const uintmax_t size = fs::file_size(path, ec);
  if (ec || size > kMaxTrajectoryBytes) {
    return Bad(path, absl::StrCat("larger than ", kMaxTrajectoryBytes >> 20, " MB"));
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) return Bad(path, "cannot be read");
  std::ostringstream text;
  text << in.rdbuf();
  ViewerPanel panel;
  panel.label = label.empty() ? FileLabel(path) : std::move(label);
  panel.source = path;
  panel.trajectory_json = text.str();
  RETURN_IF_ERROR(CheckTrajectory(panel.trajectory_json, path));
  return panel;
}

absl::StatusOr<std::string> BuildViewerPage(const std::vector<ViewerPanel>& panels,
                                            const ViewerPageOptions& options) {
  if (panels.empty()) return absl::InvalidArgumentError("trajectories: none given");
  if (panels.size() > static_cast<size_t>(kMaxPanels)) {
    return absl::InvalidArgumentError(
        absl::StrCat("trajectories: ", panels.size(), " given, at most ", kMaxPanels, " per page"));
  }
  json data;
  const std::string title = options.title.empty() ? "auvhunt episode viewer" : options.title;
  data["title"] = title;
  data["panels"] = json::array();
  for (const auto& p : panels) {
    ASSIGN_OR_RETURN(json trajectory, ParseTrajectory(p.trajectory_json, p.source));
    data["panels"].push_back({{"label", p.label.empty() ? FileLabel(p.source) : p.label},
                              {"source", p.source},
                              {"trajectory", std::move(trajectory)}});
  }
  data["notes"] = PanelNotes(data["panels"]);
  const std::string_view script = ViewerBundle();
  std::string page;
  page.reserve(script.size() + 4096);
  absl::StrAppend(&page, "<!doctype html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n",
                  "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n",
                  "<title>", EscapeHtml(title), "</title>\n</head>\n<body>\n",
                  "<div id=\"message\" class=\"note\">Loading the episode viewer&hellip;</div>\n",
                  "<noscript>This page shows auvhunt episodes and needs JavaScript.</noscript>\n",
                  "<script type=\"application/json\" id=\"auvhunt-data\">", ScriptSafe(data.dump()),
                  "</script>\n<script>");
  page.append(script.data(), script.size());
  page += "</script>\n</body>\n</html>\n";
  return page;
}

}  // namespace auvhunt::viewer

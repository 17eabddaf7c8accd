#include "learner/curriculum.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "absl/strings/str_cat.h"
#include "common/status_macros.h"
#include "nlohmann/json.hpp"

namespace auvhunt::learner {
namespace {

using nlohmann::json;

sim::Difficulty Level(int k, double gap_deg, double scale, double speed) {
  sim::Difficulty d;
  d.hunters_required = k;
  d.capture_radius_m = 40.0;
  if (gap_deg > 0) {
    d.max_gap_deg = gap_deg;
  } else {
    d.gap_rule = false;
  }
  d.start_scale = scale;
  d.evader_speed_scale = speed;
  return d;
}

absl::Status NumberAt(const json& j, const std::string& field, double* out) {
  if (!j.is_number()) return absl::InvalidArgumentError(absl::StrCat(field, ": must be a number"));
  *out = j.get<double>();
  return absl::OkStatus();
}

absl::StatusOr<sim::Difficulty> ParseLevel(const json& j, const std::string& at) {
  if (!j.is_object()) return absl::InvalidArgumentError(absl::StrCat(at, ": must be an object"));
  sim::Difficulty d;
  for (const auto& [key, value] : j.items()) {
    const std::string field = absl::StrCat(at, ".", key);
    double x = 0.0;
    if (key == "hunters_required") {
      if (!value.is_number_integer()) {
        return absl::InvalidArgumentError(absl::StrCat(field, ": must be a whole number"));
      }
      d.hunters_required = value.get<int>();
    } else if (key == "capture_radius_m") {
      RETURN_IF_ERROR(NumberAt(value, field, &x));
      d.capture_radius_m = x;
    } else if (key == "max_gap_deg") {
      if (value.is_string() && value.get<std::string>() == "none") {
        d.gap_rule = false;
      } else {
        RETURN_IF_ERROR(NumberAt(value, field, &x));
        d.max_gap_deg = x;
      }
    } else if (key == "start_scale") {
      RETURN_IF_ERROR(NumberAt(value, field, &d.start_scale));
    } else if (key == "evader_speed_scale") {
      RETURN_IF_ERROR(NumberAt(value, field, &d.evader_speed_scale));
    } else {
      return absl::InvalidArgumentError(absl::StrCat(
          field,
          ": unknown field (hunters_required, capture_radius_m, max_gap_deg, start_scale, "
          "evader_speed_scale)"));
    }
  }
  if (auto s = d.Validate(); !s.ok()) {
    return absl::InvalidArgumentError(absl::StrCat(at, ".", s.message()));
  }
  return d;
}

}  // namespace

absl::Status CurriculumConfig::Validate() const {
  if (levels.empty() || levels.size() > 64) {
    return absl::InvalidArgumentError("levels: must hold 1 to 64 levels");
  }
  for (size_t i = 0; i < levels.size(); ++i) {
    if (auto s = levels[i].Validate(); !s.ok()) {
      return absl::InvalidArgumentError(absl::StrCat("levels[", i, "].", s.message()));
    }
  }
  if (!(promote_at > 0 && promote_at <= 1)) {
    return absl::InvalidArgumentError(
        absl::StrCat("promote_at: must be in (0, 1], got ", promote_at));
  }
  if (window < 1 || window > 100000) {
    return absl::InvalidArgumentError(absl::StrCat("window: must be in [1, 100000], got ", window));
  }
  if (!(replay >= 0 && replay < 1)) {
    return absl::InvalidArgumentError(absl::StrCat("replay: must be in [0, 1), got ", replay));
  }
  return absl::OkStatus();
}

CurriculumConfig DefaultCaptureLadder() {
  CurriculumConfig c;
  c.name = "capture";
  c.levels = {Level(1, 0, 0.3, 0.5),    Level(2, 0, 0.45, 0.6),  Level(3, 240, 0.6, 0.7),
              Level(4, 180, 0.75, 0.8), Level(6, 150, 0.9, 0.9), sim::Difficulty{}};
  return c;
}

absl::StatusOr<CurriculumConfig> ParseCurriculum(const std::string& text,
                                                 const std::string& source) {
  auto fail = [&](const absl::Status& s) {
    return absl::InvalidArgumentError(absl::StrCat(source, ": ", s.message()));
  };
  json j = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return fail(absl::InvalidArgumentError("not valid JSON"));
  if (!j.is_object()) return fail(absl::InvalidArgumentError("must be a JSON object"));
  CurriculumConfig c;
  c.name = source;
  for (const auto& [key, value] : j.items()) {
    if (key == "levels") {
      if (!value.is_array()) return fail(absl::InvalidArgumentError("levels: must be an array"));
      for (size_t i = 0; i < value.size(); ++i) {
        auto level = ParseLevel(value[i], absl::StrCat("levels[", i, "]"));
        if (!level.ok()) return fail(level.status());
        c.levels.push_back(*level);
      }
    } else if (key == "promote_at" || key == "replay") {
      double x = 0.0;
      if (auto s = NumberAt(value, key, &x); !s.ok()) return fail(s);
      (key == "promote_at" ? c.promote_at : c.replay) = x;
    } else if (key == "window") {
      if (!value.is_number_integer()) {
        return fail(absl::InvalidArgumentError("window: must be a whole number"));
      }
      c.window = value.get<int>();
    } else if (key != "name") {
      return fail(absl::InvalidArgumentError(
          absl::StrCat(key, ": unknown field (levels, promote_at, window, replay)")));
    }
  }
  if (auto s = c.Validate(); !s.ok()) return fail(s);
  return c;
}

absl::StatusOr<CurriculumConfig> LoadCurriculum(const std::string& name_or_file) {
  if (name_or_file == "capture") return DefaultCaptureLadder();
  std::ifstream in(name_or_file);
  if (!in) {
    return absl::NotFoundError(absl::StrCat(
        "--curriculum: \"", name_or_file, "\" is neither \"capture\" nor a readable ladder file"));
  }
  std::stringstream text;
  text << in.rdbuf();
  // Named by its file's name (a server's folders stay out of checkpoints).
  auto c = ParseCurriculum(text.str(), std::filesystem::path(name_or_file).filename().string());
  if (!c.ok())
    return absl::InvalidArgumentError(absl::StrCat("--curriculum: ", c.status().message()));
  return c;
}

std::string CurriculumToJson(const CurriculumConfig& c) {
  json levels = json::array();
  for (const auto& d : c.levels) {
    json l = json::object();
    if (d.hunters_required > 0) l["hunters_required"] = d.hunters_required;
    if (d.capture_radius_m) l["capture_radius_m"] = *d.capture_radius_m;
    if (!d.gap_rule) {
      l["max_gap_deg"] = "none";
    } else if (d.max_gap_deg) {
      l["max_gap_deg"] = *d.max_gap_deg;
    }
    if (d.start_scale != 1.0) l["start_scale"] = d.start_scale;
    if (d.evader_speed_scale != 1.0) l["evader_speed_scale"] = d.evader_speed_scale;
    levels.push_back(l);
  }
  json j = {{"name", c.name},
            {"levels", levels},
            {"promote_at", c.promote_at},
            {"window", c.window},
            {"replay", c.replay}};
  return j.dump();
}

void LevelFeatures(const sim::Difficulty& level, const geometry::CaptureSpec& scenario_rule,
                   int num_hunters, float* out) {
  const geometry::CaptureSpec rule = sim::ApplyDifficulty(scenario_rule, level);
  const int k =
      level.hunters_required > 0 ? std::min(level.hunters_required, num_hunters) : num_hunters;
  out[0] = static_cast<float>(k) / static_cast<float>(num_hunters);
  out[1] = static_cast<float>(rule.radius_m / 100.0);
  out[2] = rule.gap_rule ? static_cast<float>(rule.max_gap_deg / 360.0) : 1.0f;
  out[3] = static_cast<float>(level.start_scale);
  out[4] = static_cast<float>(level.evader_speed_scale);
}

Curriculum::Curriculum(CurriculumConfig config, uint64_t seed)
    : config_(std::move(config)), rng_(seed ^ 0x5851f42d4c957f2dULL) {}

int Curriculum::Choose() {
  if (level_ > 0 && config_.replay > 0) {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    if (u(rng_) < config_.replay) {
      std::uniform_int_distribution<int> earlier(0, level_ - 1);
      return earlier(rng_);
    }
  }
  return level_;
}

bool Curriculum::Record(int level, bool captured) {
  if (level != level_) return false;
  window_.push_back(captured ? 1 : 0);
  while (static_cast<int>(window_.size()) > config_.window) window_.pop_front();
  if (level_ + 1 >= num_levels() || static_cast<int>(window_.size()) < config_.window) {
    return false;
  }
  if (window_successes() < config_.promote_at * config_.window) return false;
  ++level_;
  window_.clear();
  return true;
}

int Curriculum::window_successes() const {
  return static_cast<int>(std::count(window_.begin(), window_.end(), 1));
}

std::string Curriculum::SaveState() const {
  std::string window;
  for (uint8_t w : window_) window.push_back(w ? '1' : '0');
  std::ostringstream rng;
  rng << rng_;
  json j = {{"ladder", json::parse(CurriculumToJson(config_))},
            {"level", level_},
            {"window", window},
            {"rng", rng.str()}};
  return j.dump();
}

absl::Status Curriculum::RestoreState(const std::string& text) {
  json j = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object() || !j.contains("ladder") || !j.contains("level")) {
    return absl::InvalidArgumentError(
        "curriculum: the checkpoint's curriculum state is unreadable");
  }
  json mine = json::parse(CurriculumToJson(config_));
  json theirs = j["ladder"];
  mine.erase("name");
  theirs.erase("name");
  if (mine != theirs) {
    return absl::InvalidArgumentError(
        "curriculum: the checkpoint was trained on another ladder (levels, promote_at, window or "
        "replay differ); resume with the same --curriculum");
  }
  const int level = j["level"].get<int>();
  if (level < 0 || level >= num_levels()) {
    return absl::InvalidArgumentError("curriculum: the checkpoint's level is out of range");
  }
  level_ = level;
  window_.clear();
  for (char c : j.value("window", std::string())) window_.push_back(c == '1');
  std::istringstream rng(j.value("rng", std::string()));
  if (!(rng >> rng_)) return absl::InvalidArgumentError("curriculum: bad generator state");
  return absl::OkStatus();
}

}  // namespace auvhunt::learner

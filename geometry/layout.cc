#include "geometry/layout.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "common/file_guard.h"
#include "common/status_macros.h"
#include "nlohmann/json.hpp"

namespace auvhunt::geometry {
namespace {

using nlohmann::json;

// The longest layout name.
constexpr size_t kMaxLayoutName = 128;

absl::Status FieldError(const std::string& path, const std::string& reason) {
  return absl::InvalidArgumentError(absl::StrCat(path, ": ", reason));
}

std::string TypeName(const json& j) { return j.type_name(); }

// Rejects keys of `obj` not in `allowed`.
absl::Status CheckKeys(const json& obj, const std::string& path,
                       const std::set<std::string>& allowed) {
  for (auto it = obj.begin(); it != obj.end(); ++it) {
    if (allowed.count(it.key()) == 0) {
      std::string list;
      for (const auto& k : allowed) absl::StrAppend(&list, list.empty() ? "" : ", ", k);
      return FieldError(path.empty() ? it.key() : absl::StrCat(path, ".", it.key()),
                        absl::StrCat("unknown key (expected one of: ", list, ")"));
    }
  }
  return absl::OkStatus();
}

absl::StatusOr<const json*> Object(const json& parent, const std::string& key,
                                   const std::string& path, bool required) {
  auto it = parent.find(key);
  if (it == parent.end()) {
    if (required) return FieldError(path, "required field is missing");
    return nullptr;
  }
  if (!it->is_object()) {
    return FieldError(path, absl::StrCat("must be an object, got ", TypeName(*it)));
  }
  return &*it;
}

absl::StatusOr<double> Number(const json& j, const std::string& path) {
  if (!j.is_number()) {
    return FieldError(path, absl::StrCat("must be a number, got ", TypeName(j)));
  }
  const double v = j.get<double>();
  if (!std::isfinite(v)) return FieldError(path, "must be finite");
  return v;
}

// A number that is a coordinate or a length: within ±kMaxCoordinateM.
absl::StatusOr<double> Coordinate(const json& j, const std::string& path) {
  ASSIGN_OR_RETURN(const double v, Number(j, path));
  if (std::abs(v) > kMaxCoordinateM) {
    return FieldError(path, absl::StrFormat("must be within ±%g m", kMaxCoordinateM));
  }
  return v;
}

absl::StatusOr<double> OptionalNumber(const json& obj, const std::string& key,
                                      const std::string& path, double fallback) {
  auto it = obj.find(key);
  if (it == obj.end()) return fallback;
  return Number(*it, path);
}

absl::StatusOr<Vec3> Vector3(const json& j, const std::string& path) {
  if (!j.is_array()) {
    return FieldError(path, absl::StrCat("must be an array of 3 numbers, got ", TypeName(j)));
  }
  if (j.size() != 3) {
    return FieldError(path, absl::StrCat("must have 3 numbers, got ", j.size()));
  }
  Vec3 v;
  for (int i = 0; i < 3; ++i) {
    ASSIGN_OR_RETURN(v[i], Coordinate(j[i], absl::StrCat(path, "[", i, "]")));
  }
  return v;
}

absl::StatusOr<Vec3> RequiredVector3(const json& obj, const std::string& key,
                                     const std::string& path) {
  auto it = obj.find(key);
  if (it == obj.end()) return FieldError(path, "required field is missing");
  return Vector3(*it, path);
}

std::string FormatPoint(const Vec3& p) {
  return absl::StrFormat("(%g, %g, %g)", p.x(), p.y(), p.z());
}

absl::Status ParseVolume(const json& root, Layout* layout) {
  ASSIGN_OR_RETURN(const json* vol, Object(root, "volume", "volume", false));
  if (vol == nullptr) return absl::OkStatus();
  RETURN_IF_ERROR(CheckKeys(*vol, "volume", {"min", "max"}));
  ASSIGN_OR_RETURN(layout->volume.min, RequiredVector3(*vol, "min", "volume.min"));
  ASSIGN_OR_RETURN(layout->volume.max, RequiredVector3(*vol, "max", "volume.max"));
  for (int i = 0; i < 3; ++i) {
    if (layout->volume.max[i] <= layout->volume.min[i]) {
      return FieldError(absl::StrCat("volume.max[", i, "]"),
                        "must be greater than volume.min (inverted or empty volume)");
    }
  }
  return absl::OkStatus();
}

absl::Status ParseHunters(const json& root, const LayoutLimits& limits, Layout* layout) {
  auto it = root.find("hunters");
  if (it == root.end()) return FieldError("hunters", "required field is missing");
  if (!it->is_array()) {
    return FieldError("hunters", absl::StrCat("must be an array, got ", TypeName(*it)));
  }
  if (it->empty()) return FieldError("hunters", "at least one hunter is required");
  if (static_cast<int>(it->size()) > limits.max_hunters) {
    return FieldError(
        "hunters", absl::StrCat(it->size(), " hunters exceed the limit of ", limits.max_hunters));
  }
  for (size_t i = 0; i < it->size(); ++i) {
    const json& h = (*it)[i];
    const std::string path = absl::StrCat("hunters[", i, "]");
    HunterStart start;
    if (h.is_array()) {
      ASSIGN_OR_RETURN(start.pos, Vector3(h, path));
    } else if (h.is_object()) {
      RETURN_IF_ERROR(CheckKeys(h, path, {"pos", "heading_deg"}));
      ASSIGN_OR_RETURN(start.pos, RequiredVector3(h, "pos", path + ".pos"));
      auto hd = h.find("heading_deg");
      if (hd != h.end()) {
        ASSIGN_OR_RETURN(double deg, Number(*hd, path + ".heading_deg"));
        start.heading_deg = deg;
      }
    } else {
      return FieldError(
          path, absl::StrCat("must be [x, y, z] or {\"pos\": [x, y, z]}, got ", TypeName(h)));
    }
    layout->hunters.push_back(start);
  }
  return absl::OkStatus();
}

absl::Status ParseEvader(const json& root, Layout* layout) {
  ASSIGN_OR_RETURN(const json* ev, Object(root, "evader", "evader", true));
  RETURN_IF_ERROR(
      CheckKeys(*ev, "evader", {"start", "goal", "speed_kn", "perception_m", "flee_k_m"}));
  EvaderSpec& e = layout->evader;
  ASSIGN_OR_RETURN(e.start, RequiredVector3(*ev, "start", "evader.start"));
  ASSIGN_OR_RETURN(e.goal, RequiredVector3(*ev, "goal", "evader.goal"));
  ASSIGN_OR_RETURN(e.speed_kn, OptionalNumber(*ev, "speed_kn", "evader.speed_kn", e.speed_kn));
  ASSIGN_OR_RETURN(e.perception_m,
                   OptionalNumber(*ev, "perception_m", "evader.perception_m", e.perception_m));
  ASSIGN_OR_RETURN(e.flee_k_m, OptionalNumber(*ev, "flee_k_m", "evader.flee_k_m", e.flee_k_m));
  if (e.speed_kn <= 0) return FieldError("evader.speed_kn", "must be > 0");
  if (e.speed_kn > 50) return FieldError("evader.speed_kn", "must be <= 50");
  if (e.perception_m <= 0) return FieldError("evader.perception_m", "must be > 0");
  if (e.flee_k_m < 0) return FieldError("evader.flee_k_m", "must be >= 0");
  if ((e.goal - e.start).norm() < 1e-6) {
    return FieldError("evader.goal", "must differ from evader.start");
  }
  return absl::OkStatus();
}

// A speed (m/s) an obstacle may move at: within the limit (finite already).
absl::Status CheckObstacleSpeed(double speed, const std::string& path) {
  if (speed > kMaxObstacleSpeedMps) {
    return FieldError(
        path, absl::StrFormat("%g m/s is over the limit of %g m/s", speed, kMaxObstacleSpeedMps));
  }
  return absl::OkStatus();
}

absl::Status ParsePath(const json& m, const std::string& path, ObstacleSpec* spec) {
  ObstacleMotion& motion = spec->motion;
  motion.kind = ObstacleMotion::Kind::kPath;
  const json& points = m["path"];
  const std::string pp = path + ".path";
  if (!points.is_array()) {
    return FieldError(pp,
                      absl::StrCat("must be an array of [x, y] points, got ", TypeName(points)));
  }
  if (points.size() < 2) {
    return FieldError(pp, absl::StrCat("needs at least 2 points, got ", points.size()));
  }
  if (points.size() > static_cast<size_t>(kMaxPathPoints)) {
    return FieldError(pp,
                      absl::StrCat(points.size(), " points exceed the limit of ", kMaxPathPoints));
  }
  for (size_t i = 0; i < points.size(); ++i) {
    const std::string ip = absl::StrCat(pp, "[", i, "]");
    if (!points[i].is_array() || points[i].size() != 2) {
      return FieldError(ip, "must be [x, y] (2 numbers)");
    }
    Vec3 p = Vec3::Zero();
    for (int k = 0; k < 2; ++k) {
      ASSIGN_OR_RETURN(p[k], Coordinate(points[i][k], absl::StrCat(ip, "[", k, "]")));
    }
    motion.path.push_back(p);
  }
  const Vec3 centre = spec->box.Center();
  if (std::abs(motion.path[0].x() - centre.x()) > 1e-6 ||
      std::abs(motion.path[0].y() - centre.y()) > 1e-6) {
    return FieldError(pp + "[0]", absl::StrFormat("must be the obstacle's centre [%g, %g]",
                                                  centre.x(), centre.y()));
  }
  bool goes_somewhere = false;
  for (const Vec3& p : motion.path) goes_somewhere |= (p - motion.path[0]).norm() > 1e-6;
  if (!goes_somewhere) return FieldError(pp, "every point is the first: the path has no length");
  if (!m.contains("speed")) return FieldError(path + ".speed", "required with \"path\"");
  ASSIGN_OR_RETURN(motion.speed, Number(m["speed"], path + ".speed"));
  if (!(motion.speed > 0)) return FieldError(path + ".speed", "must be > 0");
  RETURN_IF_ERROR(CheckObstacleSpeed(motion.speed, path + ".speed"));
  if (m.contains("loop")) {
    if (!m["loop"].is_boolean()) return FieldError(path + ".loop", "must be a boolean");
    motion.loop = m["loop"].get<bool>();
  }
  return absl::OkStatus();
}

// obstacles[i].motion: {"velocity": [vx, vy, vz]}, {"path": [[x, y], ...],
// "speed": v, "loop": b} or {"drift": "current"}.
absl::Status ParseMotion(const json& m, const std::string& path, ObstacleSpec* spec) {
  if (!m.is_object()) {
    return FieldError(path, absl::StrCat("must be an object with \"velocity\", \"path\" or "
                                         "\"drift\", got ",
                                         TypeName(m)));
  }
  RETURN_IF_ERROR(CheckKeys(m, path, {"velocity", "path", "speed", "loop", "drift"}));
  const int kinds = static_cast<int>(m.contains("velocity")) +
                    static_cast<int>(m.contains("path")) + static_cast<int>(m.contains("drift"));
  if (kinds != 1) {
    return FieldError(path, "needs exactly one of \"velocity\", \"path\" or \"drift\"");
  }
  if (!m.contains("path")) {
    for (const char* key : {"speed", "loop"}) {
      if (m.contains(key)) return FieldError(absl::StrCat(path, ".", key), "only with \"path\"");
    }
  }
  ObstacleMotion& motion = spec->motion;
  if (m.contains("velocity")) {
    motion.kind = ObstacleMotion::Kind::kVelocity;
    ASSIGN_OR_RETURN(motion.velocity, Vector3(m["velocity"], path + ".velocity"));
    return CheckObstacleSpeed(motion.velocity.norm(), path + ".velocity");
  }
  if (m.contains("drift")) {
    const json& d = m["drift"];
    if (!d.is_string() || d.get<std::string>() != "current") {
      return FieldError(path + ".drift", "must be \"current\" (the layout's water current)");
    }
    motion.kind = ObstacleMotion::Kind::kDrift;
    return absl::OkStatus();
  }
  return ParsePath(m, path, spec);
}

absl::Status ParseObstacle(const json& o, const std::string& path, const Box& volume,
                           ObstacleSpec* spec) {
  if (!o.is_object()) {
    return FieldError(
        path, absl::StrCat("must be an object with \"rect\" or \"box\", got ", TypeName(o)));
  }
  RETURN_IF_ERROR(CheckKeys(o, path, {"rect", "box", "motion"}));
  const bool has_rect = o.contains("rect");
  const bool has_box = o.contains("box");
  if (has_rect == has_box) return FieldError(path, "needs exactly one of \"rect\" or \"box\"");
  if (has_rect) {
    const json& r = o["rect"];
    const std::string rp = path + ".rect";
    if (!r.is_array() || r.size() != 4) {
      return FieldError(rp, "must be [X, Y, H, Θ] (4 numbers)");
    }
    for (int i = 0; i < 3; ++i) {
      ASSIGN_OR_RETURN(spec->rect[i], Coordinate(r[i], absl::StrCat(rp, "[", i, "]")));
    }
    ASSIGN_OR_RETURN(spec->rect[3], Number(r[3], rp + "[3]"));
    if (spec->rect[2] <= 0) return FieldError(rp + "[2]", "diagonal must be > 0");
    if (spec->rect[3] <= 0) return FieldError(rp + "[3]", "aspect ratio must be > 0");
    spec->from_rect = true;
    spec->box = RectToBox(spec->rect[0], spec->rect[1], spec->rect[2], spec->rect[3], volume);
  } else {
    const std::string bp = path + ".box";
    if (!o["box"].is_object()) return FieldError(bp, "must be {\"min\": [..], \"max\": [..]}");
    RETURN_IF_ERROR(CheckKeys(o["box"], bp, {"min", "max"}));
    ASSIGN_OR_RETURN(spec->box.min, RequiredVector3(o["box"], "min", bp + ".min"));
    ASSIGN_OR_RETURN(spec->box.max, RequiredVector3(o["box"], "max", bp + ".max"));
    for (int i = 0; i < 3; ++i) {
      if (spec->box.max[i] <= spec->box.min[i]) {
        return FieldError(absl::StrCat(bp, ".max[", i, "]"),
                          "must be greater than min (size must be > 0)");
      }
    }
  }
  // The obstacle must overlap the volume.
  for (int i = 0; i < 3; ++i) {
    if (spec->box.max[i] <= volume.min[i] || spec->box.min[i] >= volume.max[i]) {
      return FieldError(path, "lies outside the volume");
    }
  }
  if (o.contains("motion")) RETURN_IF_ERROR(ParseMotion(o["motion"], path + ".motion", spec));
  // A path's every point keeps the obstacle overlapping the volume, as its
  // own box must.
  const std::vector<Vec3>& points = spec->motion.path;
  for (size_t k = 1; spec->motion.kind == ObstacleMotion::Kind::kPath && k < points.size(); ++k) {
    const Vec3 shift = points[k] - points[0];
    for (int i = 0; i < 2; ++i) {
      if (spec->box.max[i] + shift[i] <= volume.min[i] ||
          spec->box.min[i] + shift[i] >= volume.max[i]) {
        return FieldError(
            absl::StrCat(path, ".motion.path[", k, "]"),
            absl::StrFormat("the obstacle centred at [%g, %g] lies outside the volume",
                            points[k].x(), points[k].y()));
      }
    }
  }
  return absl::OkStatus();
}

absl::Status ParseObstacles(const json& root, const LayoutLimits& limits, Layout* layout) {
  auto it = root.find("obstacles");
  if (it == root.end()) return absl::OkStatus();
  if (!it->is_array()) {
    return FieldError("obstacles", absl::StrCat("must be an array, got ", TypeName(*it)));
  }
  if (static_cast<int>(it->size()) > limits.max_obstacles) {
    return FieldError("obstacles", absl::StrCat(it->size(), " obstacles exceed the limit of ",
                                                limits.max_obstacles));
  }
  for (size_t i = 0; i < it->size(); ++i) {
    ObstacleSpec spec;
    RETURN_IF_ERROR(
        ParseObstacle((*it)[i], absl::StrCat("obstacles[", i, "]"), layout->volume, &spec));
    layout->obstacles.push_back(spec);
  }
  return absl::OkStatus();
}

absl::Status ParseCurrent(const json& root, Layout* layout) {
  ASSIGN_OR_RETURN(const json* c, Object(root, "current", "current", false));
  if (c == nullptr) return absl::OkStatus();
  RETURN_IF_ERROR(CheckKeys(*c, "current", {"speed", "direction", "period", "preset"}));
  CurrentSpec cur;
  ASSIGN_OR_RETURN(cur.speed, OptionalNumber(*c, "speed", "current.speed", cur.speed));
  if (cur.speed < 0) return FieldError("current.speed", "must be >= 0");
  if (cur.speed > 10) return FieldError("current.speed", "must be <= 10 m/s");
  if (c->contains("direction")) {
    ASSIGN_OR_RETURN(cur.direction, Vector3((*c)["direction"], "current.direction"));
    if (cur.direction.norm() < 1e-9) return FieldError("current.direction", "must be non-zero");
  }
  ASSIGN_OR_RETURN(cur.period, OptionalNumber(*c, "period", "current.period", cur.period));
  if (cur.period <= 0) return FieldError("current.period", "must be > 0");
  if (c->contains("preset")) {
    const json& p = (*c)["preset"];
    if (!p.is_string()) return FieldError("current.preset", "must be a string");
    cur.preset = p.get<std::string>();
    if (cur.preset != "paper_current" && cur.preset != "uniform_all" && cur.preset != "shear") {
      return FieldError("current.preset", absl::StrCat("unknown preset \"", cur.preset,
                                                       "\" (paper_current, uniform_all, shear)"));
    }
  }
  layout->current = cur;
  return absl::OkStatus();
}

absl::Status ParseCapture(const json& root, Layout* layout) {
  ASSIGN_OR_RETURN(const json* c, Object(root, "capture", "capture", false));
  if (c == nullptr) return absl::OkStatus();
  RETURN_IF_ERROR(
      CheckKeys(*c, "capture", {"radius_m", "max_gap_deg", "depth_margin_m", "gap_rule"}));
  CaptureSpec& cap = layout->capture;
  ASSIGN_OR_RETURN(cap.radius_m, OptionalNumber(*c, "radius_m", "capture.radius_m", cap.radius_m));
  ASSIGN_OR_RETURN(cap.max_gap_deg,
                   OptionalNumber(*c, "max_gap_deg", "capture.max_gap_deg", cap.max_gap_deg));
  ASSIGN_OR_RETURN(
      cap.depth_margin_m,
      OptionalNumber(*c, "depth_margin_m", "capture.depth_margin_m", cap.depth_margin_m));
  if (c->contains("gap_rule")) {
    if (!(*c)["gap_rule"].is_boolean()) return FieldError("capture.gap_rule", "must be a boolean");
    cap.gap_rule = (*c)["gap_rule"].get<bool>();
  }
  if (cap.radius_m <= 0) return FieldError("capture.radius_m", "must be > 0");
  if (cap.max_gap_deg <= 0 || cap.max_gap_deg > 360) {
    return FieldError("capture.max_gap_deg", "must be in (0, 360]");
  }
  if (cap.depth_margin_m < 0) return FieldError("capture.depth_margin_m", "must be >= 0");
  return absl::OkStatus();
}

absl::Status CheckStarts(const Layout& layout, const LayoutLimits& limits) {
  auto check = [&](const Vec3& p, const std::string& path, double clearance) -> absl::Status {
    if (!layout.volume.Contains(p)) {
      return FieldError(path, absl::StrCat("start ", FormatPoint(p), " lies outside the volume"));
    }
    for (size_t k = 0; k < layout.obstacles.size(); ++k) {
      if (layout.obstacles[k].box.Distance(p) < clearance) {
        return FieldError(path, absl::StrCat("start ", FormatPoint(p), " lies inside obstacles[", k,
                                             "] (inflated by ", clearance, " m)"));
      }
    }
    return absl::OkStatus();
  };
  for (size_t i = 0; i < layout.hunters.size(); ++i) {
    RETURN_IF_ERROR(
        check(layout.hunters[i].pos, absl::StrCat("hunters[", i, "]"), limits.start_clearance_m));
    for (size_t k = 0; k < i; ++k) {
      const double apart = (layout.hunters[i].pos - layout.hunters[k].pos).norm();
      if (apart < limits.min_hunter_spacing_m) {
        return FieldError(
            absl::StrCat("hunters[", i, "]"),
            absl::StrFormat("start %s is %.2f m from hunters[%d]'s; starts must be at least %g m "
                            "apart (two safety capsules closer than that collide at step 1)",
                            FormatPoint(layout.hunters[i].pos), apart, static_cast<int>(k),
                            limits.min_hunter_spacing_m));
      }
    }
  }
  return check(layout.evader.start, "evader.start", 1.0);
}

json Vec3ToJson(const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }

json MotionToJson(const ObstacleMotion& m) {
  switch (m.kind) {
    case ObstacleMotion::Kind::kVelocity:
      return {{"velocity", Vec3ToJson(m.velocity)}};
    case ObstacleMotion::Kind::kPath: {
      json points = json::array();
      for (const Vec3& p : m.path) points.push_back({p.x(), p.y()});
      return {{"path", points}, {"speed", m.speed}, {"loop", m.loop}};
    }
    case ObstacleMotion::Kind::kDrift:
      return {{"drift", "current"}};
    case ObstacleMotion::Kind::kStatic:
      break;
  }
  return json::object();
}

}  // namespace

Box RectToBox(double x, double y, double diagonal, double aspect, const Box& volume) {
  const double length = diagonal / std::sqrt(1.0 + aspect * aspect);
  const double width = aspect * length;
  Box b;
  b.min = Vec3(x - 0.5 * length, y - 0.5 * width, volume.min.z());
  b.max = Vec3(x + 0.5 * length, y + 0.5 * width, volume.max.z());
  return b;
}

// Builds the document as nlohmann's DOM parser does, through json::sax_parse,
// and keeps where the parse is (O(depth)), so a syntax error or a number
// overflow names the field it stopped in ("obstacles[0].rect[0]"), as the
// checks after parsing do. Linear in the text on good and bad input alike
// (the callback parser rescans the parent container at every object's end).
class LayoutSax {
 public:
  explicit LayoutSax(json* root) : dom_(*root, /*allow_exceptions=*/true) {}

  bool null() { return Value(dom_.null()); }
  bool boolean(bool v) { return Value(dom_.boolean(v)); }
  bool number_integer(json::number_integer_t v) { return Value(dom_.number_integer(v)); }
  bool number_unsigned(json::number_unsigned_t v) { return Value(dom_.number_unsigned(v)); }
  bool number_float(json::number_float_t v, const json::string_t& s) {
    return Value(dom_.number_float(v, s));
  }
  bool string(json::string_t& v) { return Value(dom_.string(v)); }
  bool binary(json::binary_t& v) { return Value(dom_.binary(v)); }
  bool start_object(std::size_t n) {
    frames_.push_back(Frame{false, 0, "", false});
    return dom_.start_object(n);
  }
  bool key(json::string_t& k) {
    frames_.back().key = k;
    frames_.back().value_done = false;
    return dom_.key(k);
  }
  bool end_object() {
    frames_.pop_back();
    return Value(dom_.end_object());
  }
  bool start_array(std::size_t n) {
    frames_.push_back(Frame{true, 0, "", false});
    return dom_.start_array(n);
  }
  bool end_array() {
    frames_.pop_back();
    return Value(dom_.end_array());
  }
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception& e) {
    // "[json.exception.parse_error.101] parse error at line 3, column 5: syntax
    // error ..." without the library's prefix: "line 3, column 5: syntax error ...".
    error_ = e.what();
    const size_t at = error_.find(" at line ");
    if (at != std::string::npos) error_ = error_.substr(at + 4);
    return false;
  }

  // The syntax error's text ("" when there was none).
  const std::string& error() const { return error_; }
  // The field being parsed, "(document)" at the top; long paths cut at 200.
  // After an object's member has ended, the object itself: a trailing comma
  // after `"max_steps": 500` is the layout's error, not max_steps'.
  std::string Path() const {
    std::string path;
    for (const Frame& f : frames_) {
      if (f.is_array) {
        absl::StrAppend(&path, "[", f.index, "]");
      } else if (!f.key.empty() && !f.value_done) {
        absl::StrAppend(&path, path.empty() ? "" : ".", f.key);
      }
      if (path.size() > 200) return path.substr(0, 200) + "…";
    }
    return path.empty() ? "(document)" : path;
  }

 private:
  struct Frame {
    bool is_array;
    int64_t index;    // elements of an array completed
    std::string key;  // an object's current key
    bool value_done;  // its value has ended
  };
  // A value ended: the array holding it moves to its next element.
  bool Value(bool ok) {
    if (!frames_.empty()) {
      if (frames_.back().is_array) {
        ++frames_.back().index;
      } else {
        frames_.back().value_done = true;
      }
    }
    return ok;
  }
  nlohmann::detail::json_sax_dom_parser<json> dom_;
  std::vector<Frame> frames_;
  std::string error_;
};

absl::StatusOr<Layout> ParseLayout(const std::string& json_text, const LayoutLimits& limits,
                                   const std::string& base_dir) {
  json root;
  LayoutSax sax(&root);
  try {
    if (!json::sax_parse(json_text, &sax) || !sax.error().empty()) {
      return absl::InvalidArgumentError(
          absl::StrCat(sax.Path(), ": invalid JSON at ", sax.error()));
    }
  } catch (const json::exception& e) {  // a number overflow, from the document's builder
    return absl::InvalidArgumentError(absl::StrCat(sax.Path(), ": invalid JSON: ", e.what()));
  }
  if (!root.is_object()) {
    return FieldError("(document)", absl::StrCat("must be a JSON object, got ", TypeName(root)));
  }
  RETURN_IF_ERROR(CheckKeys(root, "",
                            {"name", "volume", "hunters", "evader", "obstacles", "current",
                             "capture", "max_steps", "octomap"}));
  Layout layout;
  if (root.contains("name")) {
    if (!root["name"].is_string()) return FieldError("name", "must be a string");
    layout.name = root["name"].get<std::string>();
    // The name goes into every checkpoint and exported actor of a run.
    if (layout.name.size() > kMaxLayoutName) {
      return FieldError("name", absl::StrCat("at most ", kMaxLayoutName, " characters, got ",
                                             layout.name.size()));
    }
  }
  RETURN_IF_ERROR(ParseVolume(root, &layout));
  RETURN_IF_ERROR(ParseHunters(root, limits, &layout));
  RETURN_IF_ERROR(ParseEvader(root, &layout));
  RETURN_IF_ERROR(ParseObstacles(root, limits, &layout));
  RETURN_IF_ERROR(ParseCurrent(root, &layout));
  for (size_t i = 0; i < layout.obstacles.size(); ++i) {
    if (layout.obstacles[i].motion.kind == ObstacleMotion::Kind::kDrift && !layout.current) {
      return FieldError(absl::StrCat("obstacles[", i, "].motion.drift"),
                        "the layout has no \"current\" to drift with");
    }
  }
  RETURN_IF_ERROR(ParseCapture(root, &layout));
  if (root.contains("max_steps")) {
    const json& m = root["max_steps"];
    if (!m.is_number_integer()) return FieldError("max_steps", "must be an integer");
    const auto v = m.get<int64_t>();
    if (v < 1 || v > limits.max_steps) {
      return FieldError("max_steps", absl::StrCat("must be in [1, ", limits.max_steps, "]"));
    }
    layout.max_steps = static_cast<int>(v);
  }
  if (root.contains("octomap")) {
    const json& o = root["octomap"];
    if (!o.is_object()) return FieldError("octomap", "must be {\"file\": \"map.bt\"}");
    RETURN_IF_ERROR(CheckKeys(o, "octomap", {"file"}));
    if (!o.contains("file") || !o["file"].is_string() || o["file"].get<std::string>().empty()) {
      return FieldError("octomap.file", "must be a non-empty string");
    }
    std::string file = o["file"].get<std::string>();
    if (file[0] != '/') file = base_dir + "/" + file;
    layout.octomap = OctomapSpec{file};
  }
  RETURN_IF_ERROR(CheckStarts(layout, limits));
  return layout;
}

absl::StatusOr<Layout> LoadLayoutFile(const std::string& path, const LayoutLimits& limits) {
  ASSIGN_OR_RETURN(const std::string text,
                   ReadRegularFile(path, limits.max_file_bytes, "layout file"));
  const auto slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : path.substr(0, slash);
  auto layout = ParseLayout(text, limits, dir);
  if (!layout.ok()) {
    return absl::Status(layout.status().code(),
                        absl::StrCat(path, ": ", layout.status().message()));
  }
  return layout;
}

std::string LayoutToJson(const Layout& layout) {
  json root;
  root["name"] = layout.name;
  root["volume"] = {{"min", Vec3ToJson(layout.volume.min)}, {"max", Vec3ToJson(layout.volume.max)}};
  json hunters = json::array();
  for (const auto& h : layout.hunters) {
    if (h.heading_deg) {
      hunters.push_back({{"pos", Vec3ToJson(h.pos)}, {"heading_deg", *h.heading_deg}});
    } else {
      hunters.push_back(Vec3ToJson(h.pos));
    }
  }
  root["hunters"] = hunters;
  const EvaderSpec& e = layout.evader;
  root["evader"] = {{"start", Vec3ToJson(e.start)},
                    {"goal", Vec3ToJson(e.goal)},
                    {"speed_kn", e.speed_kn},
                    {"perception_m", e.perception_m},
                    {"flee_k_m", e.flee_k_m}};
  json obstacles = json::array();
  for (const auto& o : layout.obstacles) {
    json obstacle;
    if (o.from_rect) {
      obstacle = {{"rect", {o.rect[0], o.rect[1], o.rect[2], o.rect[3]}}};
    } else {
      obstacle = {{"box", {{"min", Vec3ToJson(o.box.min)}, {"max", Vec3ToJson(o.box.max)}}}};
    }
    if (o.moving()) obstacle["motion"] = MotionToJson(o.motion);
    obstacles.push_back(std::move(obstacle));
  }
  root["obstacles"] = obstacles;
  if (layout.current) {
    const CurrentSpec& c = *layout.current;
    root["current"] = {{"speed", c.speed},
                       {"direction", Vec3ToJson(c.direction)},
                       {"period", c.period},
                       {"preset", c.preset}};
  }
  const CaptureSpec& cap = layout.capture;
  root["capture"] = {{"radius_m", cap.radius_m},
                     {"max_gap_deg", cap.max_gap_deg},
                     {"depth_margin_m", cap.depth_margin_m},
                     {"gap_rule", cap.gap_rule}};
  root["max_steps"] = layout.max_steps;
  if (layout.octomap) root["octomap"] = {{"file", layout.octomap->file}};
  return root.dump(2);
}

}  // namespace auvhunt::geometry

// Scenario layouts: the user-facing description of a hunting world
// (docs/layouts.md). A Layout is plain data; ParseLayout validates it
// completely, so a Layout that came out of ParseLayout can be built into a
// World.
#ifndef AUVHUNT_GEOMETRY_LAYOUT_H_
#define AUVHUNT_GEOMETRY_LAYOUT_H_

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "geometry/box.h"

namespace auvhunt::geometry {

// A hunter's start. `heading_deg` absent = face the evader's start
// (docs/model.md#vehicles-and-control).
struct HunterStart {
  Vec3 pos;
  std::optional<double> heading_deg;
};

// The evader's start, goal and behaviour parameters (docs/model.md#the-evader,
// docs/layouts.md).
struct EvaderSpec {
  Vec3 start;
  Vec3 goal;                   // may lie outside the volume
  double speed_kn = 4.0;       // speed over ground, knots, > 0
  double perception_m = 50.0;  // hunters within this range are perceived, > 0
  double flee_k_m = 50.0;      // flee gain k (m), >= 0
};

// The fastest an obstacle may move (m/s): about four times a hunter's top
// speed, so the sub-step checks still see every contact (docs/layouts.md).
inline constexpr double kMaxObstacleSpeedMps = 10.0;
// The most waypoints an obstacle's path may have.
inline constexpr int kMaxPathPoints = 1000;

// How an obstacle moves (docs/layouts.md, "Moving obstacles"). The box keeps
// its size and orientation; its position at time t is the written box
// displaced by ObstacleDisplacement (geometry/obstacle_motion.h), a closed
// form of t, so every episode and back-end sees the same motion.
struct ObstacleMotion {
  enum class Kind {
    kStatic,    // the written box, always
    kVelocity,  // written box + velocity · t
    kPath,      // the centre (x, y) runs along `path` at `speed`
    kDrift,     // carried by the layout's water current at the centre's depth
  };
  Kind kind = Kind::kStatic;
  Vec3 velocity = Vec3::Zero();  // kVelocity: m/s, |velocity| <= kMaxObstacleSpeedMps
  // kPath: the centre's waypoints (x, y; z = 0), at least 2, the first the
  // written box's own centre; at least one differs from it.
  std::vector<Vec3> path;
  double speed = 0.0;  // kPath: m/s, in (0, kMaxObstacleSpeedMps]
  // kPath: true = from the last point back to the first and round again;
  // false = back and forth along the path.
  bool loop = true;
};

// An obstacle as written in the file: the paper's W(X, Y, H, Θ) rectangle or
// an explicit box. `box` always holds the resolved axis-aligned box (where
// a moving obstacle is at t = 0).
struct ObstacleSpec {
  bool from_rect = false;
  double rect[4] = {0, 0, 0, 0};  // X, Y, H (diagonal), Θ (aspect), when from_rect
  Box box;
  ObstacleMotion motion;
  bool moving() const { return motion.kind != ObstacleMotion::Kind::kStatic; }
};

// Water current (docs/model.md#currents). Absent in the file = still water
// (speed 0).
struct CurrentSpec {
  double speed = 0.0;                    // V_c, m/s, >= 0
  Vec3 direction{1.0, 1.0, 0.0};         // normalised on use; non-zero
  double period = 300.0;                 // P, s, > 0
  std::string preset = "paper_current";  // paper_current | uniform_all | shear
};

// Capture rule thresholds (docs/model.md#capture-rule-and-termination).
struct CaptureSpec {
  double radius_m = 40.0;        // every hunter within this 3D distance, > 0
  double max_gap_deg = 120.0;    // largest bearing gap around the evader, (0, 360]
  double depth_margin_m = 10.0;  // evader depth within hunters' z range ± margin, >= 0
  bool gap_rule = true;          // false = no bearing-gap condition
};

// Optional occupancy map from an OctoMap .bt file, used as obstacles.
struct OctomapSpec {
  std::string file;  // resolved path (relative paths resolve against the layout's folder)
};

// A complete scenario layout.
struct Layout {
  std::string name = "unnamed";
  Box volume{{0, 0, 0}, {500, 500, 200}};
  std::vector<HunterStart> hunters;
  EvaderSpec evader;
  std::vector<ObstacleSpec> obstacles;
  std::optional<CurrentSpec> current;
  CaptureSpec capture;
  int max_steps = 500;
  std::optional<OctomapSpec> octomap;
};

// Every coordinate and length of a layout (volume corners, starts, goals,
// obstacle corners, rect centres and diagonals) lies within ±this (m), so
// every number derived from it stays finite (docs/layouts.md).
inline constexpr double kMaxCoordinateM = 10000.0;

// Limits a layout must respect (docs/layouts.md, configurable).
struct LayoutLimits {
  int max_hunters = 64;
  int max_obstacles = 4096;
  int max_steps = 100000;
  // LoadLayoutFile reads regular files of at most this many bytes.
  uint64_t max_file_bytes = 64ull << 20;
  // Starts must keep at least this distance (m) from every obstacle: the
  // safety capsule's half length (docs/model.md#vehicles-and-control).
  double start_clearance_m = 2.0;
  // Two hunters' starts lie at least this far apart (m): the safety
  // capsule's 4 m tip to tip, so no episode begins in a hunter collision.
  double min_hunter_spacing_m = 4.0;
};

// Parses and validates a layout from JSON text. Every error is
// INVALID_ARGUMENT and its message starts with the offending field path,
// e.g. "obstacles[3].rect[2]: diagonal must be > 0". Unknown keys are errors.
// `base_dir` resolves a relative octomap file path.
absl::StatusOr<Layout> ParseLayout(const std::string& json_text, const LayoutLimits& limits = {},
                                   const std::string& base_dir = ".");

// Reads and parses a layout file. NOT_FOUND if the file cannot be read,
// INVALID_ARGUMENT for a directory, FIFO or device, RESOURCE_EXHAUSTED for a
// file over limits.max_file_bytes (nothing read).
absl::StatusOr<Layout> LoadLayoutFile(const std::string& path, const LayoutLimits& limits = {});

// Serialises a layout to JSON text that ParseLayout reads back to an equal
// layout (rect obstacles stay rects).
std::string LayoutToJson(const Layout& layout);

// The box of the paper's W(X, Y, H, Θ): length along x L = H/√(1+Θ²), width
// along y Θ·L, full depth of `volume` (docs/model.md#world-and-obstacles).
Box RectToBox(double x, double y, double diagonal, double aspect, const Box& volume);

}  // namespace auvhunt::geometry

#endif  // AUVHUNT_GEOMETRY_LAYOUT_H_

#include "sim/trajectory.h"

#include <cmath>

#include "common/atomic_file.h"
#include "geometry/obstacle_motion.h"
#include "nlohmann/json.hpp"
#include "sim/env_config.h"

namespace auvhunt::sim {
namespace {

using nlohmann::json;

// Sonar distances, bearings and reward terms at 0.1 mm / 0.1 mrad: the
// files stay small and every figure a viewer shows is exact.
double Rounded(double v) { return std::round(v * 1e4) / 1e4; }

json SonarJson(const std::vector<geometry::SonarReading>& sonar) {
  json hunters = json::array();
  for (const auto& reading : sonar) {
    json zones = json::array();
    for (const auto& z : reading.zones) {
      zones.push_back({Rounded(z.bearing), Rounded(z.distance), z.hit ? 1 : 0});
    }
    hunters.push_back(std::move(zones));
  }
  return hunters;
}

// A flat [rows * cols] float array as rows of `cols`.
json Rows(const std::vector<float>& flat, size_t cols) {
  json rows = json::array();
  for (size_t r = 0; cols > 0 && (r + 1) * cols <= flat.size(); ++r) {
    json row = json::array();
    for (size_t c = 0; c < cols; ++c) row.push_back(Rounded(flat[r * cols + c]));
    rows.push_back(std::move(row));
  }
  return rows;
}

json BoxJson(const geometry::Box& b) {
  return {b.min.x(), b.min.y(), b.min.z(), b.max.x(), b.max.y(), b.max.z()};
}

json FrameJson(const TrajectoryFrame& f) {
  json hunters = json::array();
  for (const auto& h : f.hunters) {
    hunters.push_back({h.position.x(), h.position.y(), h.position.z(), h.heading, h.u, h.w, h.r});
  }
  json frame = {
      {"t", f.t}, {"hunters", hunters}, {"evader", {f.evader.x(), f.evader.y(), f.evader.z()}}};
  const size_t n = f.hunters.size();
  if (!f.sonar.empty()) frame["sonar"] = SonarJson(f.sonar);
  if (n > 1 && !f.information_ages.empty())
    frame["information_ages"] = Rows(f.information_ages, n - 1);
  if (!f.reward_terms.empty()) frame["reward_terms"] = Rows(f.reward_terms, kNumRewardTerms);
  return frame;
}

}  // namespace

std::string TrajectoryToJson(const geometry::Layout& layout, const RecordedEpisode& episode,
                             const EpisodeConfig& episode_config) {
  const double dt = episode_config.dt;
  json root;
  root["format"] = "auvhunt.trajectory.v1";
  root["scenario"] = layout.name;
  root["seed"] = episode.summary.seed;
  root["episode"] = episode.summary.episode;
  root["outcome"] = OutcomeName(episode.summary.outcome);
  root["steps"] = episode.summary.steps;
  root["first_detection_step"] = episode.summary.first_detection_step;
  root["layout"] = json::parse(geometry::LayoutToJson(layout));
  root["dt"] = dt;
  root["reward"] = RewardPresetName(episode_config.reward);
  json boxes = json::array();
  std::vector<int> moving;
  for (size_t i = 0; i < layout.obstacles.size(); ++i) {
    boxes.push_back(BoxJson(layout.obstacles[i].box));
    if (layout.obstacles[i].moving()) moving.push_back(static_cast<int>(i));
  }
  root["obstacle_boxes"] = boxes;
  // Moving obstacles: their indices, and each frame's boxes of them
  // ("moving_boxes", in that order).
  if (!moving.empty()) root["moving_obstacles"] = moving;
  const geometry::SonarConfig sonar =
      episode.world ? episode.world->options().sonar : geometry::SonarConfig{};
  root["sonar_config"] = {{"range_m", sonar.range_m},
                          {"half_fov_deg", sonar.half_fov_deg},
                          {"zones", geometry::kSonarZones}};
  json term_names = json::array();
  for (int k = 0; k < kNumRewardTerms; ++k) term_names.push_back(RewardTermName(k));
  root["reward_term_names"] = term_names;
  json frames = json::array();
  for (const auto& f : episode.frames) {
    json frame = FrameJson(f);
    if (!moving.empty()) {
      json at = json::array();
      for (int i : moving)
        at.push_back(BoxJson(ObstacleBoxAt(layout.obstacles[i], layout, f.t * dt)));
      frame["moving_boxes"] = std::move(at);
    }
    frames.push_back(std::move(frame));
  }
  root["frames"] = std::move(frames);
  if (!episode.frames.empty()) {
    const Vec3& e = episode.frames.back().evader;
    root["end_point"] = {e.x(), e.y(), e.z()};
  }
  return root.dump();
}

absl::Status WriteTrajectoryFile(const std::string& path, const geometry::Layout& layout,
                                 const RecordedEpisode& episode,
                                 const EpisodeConfig& episode_config) {
  return WriteFileAtomically(path, TrajectoryToJson(layout, episode, episode_config) + "\n");
}

}  // namespace auvhunt::sim

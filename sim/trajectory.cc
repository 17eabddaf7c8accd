#include "sim/trajectory.h"

#include <cstdio>

#include "absl/strings/str_cat.h"
#include "common/atomic_file.h"
#include "nlohmann/json.hpp"

namespace auvhunt::sim {

std::string TrajectoryToJson(const geometry::Layout& layout, const RecordedEpisode& episode,
                             double dt) {
  using nlohmann::json;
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
  json frames = json::array();
  for (const auto& f : episode.frames) {
    json hunters = json::array();
    for (const auto& h : f.hunters) {
      hunters.push_back({h.position.x(), h.position.y(), h.position.z(), h.heading, h.u, h.w, h.r});
    }
    frames.push_back(
        {{"t", f.t}, {"hunters", hunters}, {"evader", {f.evader.x(), f.evader.y(), f.evader.z()}}});
  }
  root["frames"] = frames;
  if (!episode.frames.empty()) {
    const Vec3& e = episode.frames.back().evader;
    root["end_point"] = {e.x(), e.y(), e.z()};
  }
  return root.dump();
}

absl::Status WriteTrajectoryFile(const std::string& path, const geometry::Layout& layout,
                                 const RecordedEpisode& episode, double dt) {
  return WriteFileAtomically(path, TrajectoryToJson(layout, episode, dt) + "\n");
}

}  // namespace auvhunt::sim

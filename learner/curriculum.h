// The capture curriculum (docs/model.md#curriculum): a ladder of levels, each
// a sim::Difficulty, climbed as the team's success at its level rises.
// Training only: exported actors, evaluations and every reported figure use
// the scenario's own rule. Torch-free.
#ifndef AUVHUNT_LEARNER_CURRICULUM_H_
#define AUVHUNT_LEARNER_CURRICULUM_H_

#include <cstdint>
#include <deque>
#include <random>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "geometry/layout.h"
#include "sim/difficulty.h"

namespace auvhunt::learner {

// A ladder: its levels, easiest first (the last is normally the scenario's
// own rule, a default Difficulty), and when to climb it.
struct CurriculumConfig {
  std::string name;  // "capture" (the default ladder) or the file's name
  std::vector<sim::Difficulty> levels;
  double promote_at = 0.8;  // success over the window that promotes, (0, 1]
  int window = 200;         // the level's last episodes counted, [1, 100000]
  double replay = 0.2;      // share of episodes at a uniformly chosen earlier level, [0, 1)
  // INVALID_ARGUMENT naming the field (levels[2].start_scale, promote_at, ...).
  absl::Status Validate() const;
};

// The default ladder, "capture" (k, radius, gap, start scale, evader speed):
// 0: 1, 40 m, none, 0.3, 0.5 · 1: 2, 40, none, 0.45, 0.6 · 2: 3, 40, 240°,
// 0.6, 0.7 · 3: 4, 40, 180°, 0.75, 0.8 · 4: 6, 40, 150°, 0.9, 0.9 · 5: the
// scenario's rule.
CurriculumConfig DefaultCaptureLadder();

// A ladder from JSON: {"levels": [{"hunters_required": 1, "capture_radius_m":
// 40, "max_gap_deg": "none" | 240, "start_scale": 0.3, "evader_speed_scale":
// 0.5}, ...], "promote_at": 0.8, "window": 200, "replay": 0.2}; a level's
// omitted fields keep the scenario's. INVALID_ARGUMENT naming `source` and
// the field (an unknown one too).
absl::StatusOr<CurriculumConfig> ParseCurriculum(const std::string& json,
                                                 const std::string& source);
// "capture" (the default ladder) or a ladder file's path.
absl::StatusOr<CurriculumConfig> LoadCurriculum(const std::string& name_or_file);
// The ladder as ParseCurriculum reads it (exact doubles).
std::string CurriculumToJson(const CurriculumConfig& config);

// Numbers describing a level to a value network: k / hunters, radius / 100,
// the largest gap / 360 (1 with no gap rule), start scale, evader speed
// scale; the scenario's own rule fills what the level leaves unset.
inline constexpr int kLevelFeatures = 5;
void LevelFeatures(const sim::Difficulty& level, const geometry::CaptureSpec& scenario_rule,
                   int num_hunters, float* out);

// Where a run stands on its ladder.
class Curriculum {
 public:
  Curriculum(CurriculumConfig config, uint64_t seed);

  const CurriculumConfig& config() const { return config_; }
  int level() const { return level_; }
  int num_levels() const { return static_cast<int>(config_.levels.size()); }
  const sim::Difficulty& difficulty(int level) const { return config_.levels[level]; }
  // True when `level` is the scenario's own rule (a default Difficulty).
  bool IsTask(int level) const { return config_.levels[level].IsDefault(); }

  // The level of an episode that starts: the current one or, with
  // probability `replay` (when there is an earlier one), a uniformly chosen
  // earlier one.
  int Choose();
  // An episode at `level` ended. Only episodes at the current level count;
  // returns true when this one promoted (the window is then cleared).
  bool Record(int level, bool captured);
  // Successes and episodes in the current level's window.
  int window_successes() const;
  int window_size() const { return static_cast<int>(window_.size()); }

  // The level, its window and the generator as JSON, and back; Restore
  // refuses (INVALID_ARGUMENT naming `curriculum`) a state of another ladder.
  std::string SaveState() const;
  absl::Status RestoreState(const std::string& json);

 private:
  CurriculumConfig config_;
  int level_ = 0;
  std::deque<uint8_t> window_;
  std::mt19937_64 rng_;
};

}  // namespace auvhunt::learner

#endif  // AUVHUNT_LEARNER_CURRICULUM_H_

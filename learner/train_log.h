// What a training run writes as it goes: the per-episode metrics.csv, the
// evaluations' eval.csv (both kept across resumes) and the progress line.
#ifndef AUVHUNT_LEARNER_TRAIN_LOG_H_
#define AUVHUNT_LEARNER_TRAIN_LOG_H_

#include <cstdint>
#include <fstream>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "learner/sac_agent.h"
#include "sim/batched_env.h"
#include "sim/evaluation.h"

namespace auvhunt::learner {

// Which rows of an existing CSV file a resumed run keeps (by default none:
// the file starts afresh, header only).
struct KeptRows {
  int64_t max_rows = 0;  // the first this many data rows
  // ... and of those only rows whose first column (an episode count) is at
  // most this: eval.csv drops the evaluations made after the checkpoint.
  int64_t max_first_column = std::numeric_limits<int64_t>::max();
  // Appended to each kept row: the value of a column the header gained
  // since the rows were written ("" = none).
  std::string row_suffix;
};

// A CSV file written row by row, flushed after each.
class CsvLog {
 public:
  // Opens `path` with `header` and the rows `kept` keeps of the file already
  // there. The new start is written to path.tmp and renamed over `path`, so
  // the file is never truncated in place: a kill while opening leaves the old
  // file or the new one, whole. INTERNAL naming the path on failure.
  static absl::StatusOr<std::unique_ptr<CsvLog>> Open(const std::string& path,
                                                      const std::string& header,
                                                      const KeptRows& kept);
  void Row(const std::string& row);

 private:
  CsvLog() = default;
  std::ofstream out_;
};

// The header of metrics.csv: one row per training episode; `with_level`
// adds a last column, the curriculum level the episode ran at.
std::string MetricsHeader(bool with_level = false);

// The eval.csv header and row of a frozen evaluation after `episodes`.
std::string EvalHeader();
std::string EvalRow(int episodes, const sim::Proportion& success, double mean_steps,
                    double mean_reward_per_step);

// Each running episode's reward terms, summed over its steps and averaged
// over its hunters: metrics.csv's term columns.
class EpisodeTermSums {
 public:
  EpisodeTermSums(int num_envs, int num_hunters)
      : hunters_(num_hunters), sums_(static_cast<size_t>(num_envs) * sim::kNumRewardTerms, 0.0) {}
  // Adds a batched step's terms (its reward_terms [N][H][kNumRewardTerms]).
  void Add(const sim::BatchStep& step);
  // The sums of env `env`'s episode (kNumRewardTerms numbers).
  const double* of(int env) const {
    return &sums_[static_cast<size_t>(env) * sim::kNumRewardTerms];
  }
  // Starts env `env`'s next episode from zero.
  void Clear(int env);

 private:
  int hunters_;
  std::vector<double> sums_;
};

// One metrics.csv row: episode `index` (its seed number `seed_episode`),
// its summary, the mean over hunters of each reward term's sum
// (`term_sums`, kNumRewardTerms), and the learner's state after it.
struct EpisodeRow {
  int index = 0;
  int64_t seed_episode = 0;
  const sim::EpisodeSummary* summary = nullptr;
  const double* term_sums = nullptr;
  int64_t env_steps = 0;
  int64_t updates = 0;
  UpdateStats stats;
  double wall_s = 0.0;
  // The curriculum level (−1: none, no column). A capture at a level easier
  // than the scenario's rule is written "level_capture", never "capture".
  int level = -1;
  bool level_capture = false;
};
std::string MetricsRow(const EpisodeRow& row);

// What the progress line of a training run shows.
struct ProgressInfo {
  int episodes = 0, target = 0;
  int64_t env_steps = 0, updates = 0;
  int recent = 0, recent_successes = 0;  // over the last `recent` episodes
  double reward_per_step = 0.0;          // a running mean
  double alpha = 0.0;
  // What `alpha` is: SAC's temperature, MADDPG's "noise"; "" = not shown
  // (imitation trains none; before the first update there is none).
  std::string alpha_name = "alpha";
  double steps_per_s = 0.0;
  double eta_s = 0.0;
  int guide_handover = -1;  // the jump-start's H (−1: no guide)
  // The curriculum's part (CurriculumRun::ProgressSuffix; "" without one).
  std::string curriculum;
};
std::string ProgressLine(const ProgressInfo& p);

// A run's time left: `left` episodes at `per_episode_s` each (the recent
// rate), cut to what is left of the wall-time cap `cap_s` after `elapsed_s`
// (pretraining included; 0 = no cap).
double EtaSeconds(double per_episode_s, int left, double cap_s, double elapsed_s);

// "42 s", "12 min", "1.5 h".
std::string FormatDuration(double seconds);

}  // namespace auvhunt::learner

#endif  // AUVHUNT_LEARNER_TRAIN_LOG_H_

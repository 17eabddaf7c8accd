// What a training run writes as it goes: the per-episode metrics.csv, the
// evaluations' eval.csv (both kept across resumes) and the progress line.
#ifndef AUVHUNT_LEARNER_TRAIN_LOG_H_
#define AUVHUNT_LEARNER_TRAIN_LOG_H_

#include <cstdint>
#include <fstream>
#include <string>

#include "learner/sac_agent.h"
#include "sim/batched_env.h"
#include "sim/evaluation.h"

namespace auvhunt::learner {

// A CSV file written row by row, flushed after each.
class CsvLog {
 public:
  // Opens `path` with `header`; when `resume`, keeps the first `keep` rows
  // already there (the episodes before the checkpoint) and drops the rest.
  CsvLog(const std::string& path, const std::string& header, int keep, bool resume);
  void Row(const std::string& row);

 private:
  std::ofstream out_;
};

// The header of metrics.csv: one row per training episode.
std::string MetricsHeader();

// The eval.csv header and row of a frozen evaluation after `episodes`.
std::string EvalHeader();
std::string EvalRow(int episodes, const sim::Proportion& success, double mean_steps,
                    double mean_reward_per_step);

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
};
std::string MetricsRow(const EpisodeRow& row);

// What the progress line of a training run shows.
struct ProgressInfo {
  int episodes = 0, target = 0;
  int64_t env_steps = 0, updates = 0;
  int recent = 0, recent_successes = 0;  // over the last `recent` episodes
  double reward_per_step = 0.0;          // a running mean
  double alpha = 0.0;
  double steps_per_s = 0.0;
  double eta_s = 0.0;
  int guide_handover = -1;  // the jump-start's H (−1: no guide)
};
std::string ProgressLine(const ProgressInfo& p);

// "42 s", "12 min", "1.5 h".
std::string FormatDuration(double seconds);

}  // namespace auvhunt::learner

#endif  // AUVHUNT_LEARNER_TRAIN_LOG_H_

// What the ranks of a data-parallel run exchange besides tensors
// (docs/distributed.md): a folder's files as one blob (rank 0's agent at
// the start and after a resume) and the episodes each rank ended during a
// rollout (pooled on every rank in rank order). Torch-free.
#ifndef AUVHUNT_LEARNER_RANK_SYNC_H_
#define AUVHUNT_LEARNER_RANK_SYNC_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"

namespace auvhunt::learner {

// The regular files of folder `dir` (not its subfolders) as one blob.
// INTERNAL naming the file that cannot be read.
absl::StatusOr<std::string> PackFolder(const std::string& dir);
// Writes the files of `blob` into folder `dir` (created). INVALID_ARGUMENT
// for a damaged blob, INTERNAL naming a file that cannot be written.
absl::Status UnpackFolder(const std::string& blob, const std::string& dir);

// An episode one rank ended: what the pooled bookkeeping needs, and its
// metrics.csv row after the episode column.
struct EndedEpisode {
  int level = -1;  // its curriculum level (−1: none)
  bool captured = false;
  double reward_per_step = 0.0;
  std::string row_tail;  // ",seed_episode,outcome,…" (MetricsRow without its first column)
};
std::string EncodeEnded(const std::vector<EndedEpisode>& episodes);
absl::StatusOr<std::vector<EndedEpisode>> DecodeEnded(const std::string& text);

// The largest seed_episode among the first `max_rows` rows of metrics.csv
// at `path` (−1: none): where a run of one process had begun episodes.
int64_t MaxSeedEpisode(const std::string& path, int64_t max_rows);

// True when the CSV file at `path` exists and its header's last column is
// "rank" (a run once trained on several ranks keeps the column).
bool CsvHasRankColumn(const std::string& path);

}  // namespace auvhunt::learner

#endif  // AUVHUNT_LEARNER_RANK_SYNC_H_

// The learner service's runs on disk: RUNS/runs/RUN_ID/ is the folder
// `auvhunt train --out` writes, plus run.json, the service's record of the
// run (its state, its flags), written atomically on every change. Records
// outlive the service: a store opened again finds every run, and a run
// recorded as running is then interrupted. Proto- and gRPC-free.
#ifndef AUVHUNT_SERVER_RUN_STORE_H_
#define AUVHUNT_SERVER_RUN_STORE_H_

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/status/statusor.h"
#include "absl/synchronization/mutex.h"

namespace auvhunt::server {

enum class RunState { kRunning, kFinished, kStopped, kFailed, kInterrupted };

// "running", "finished", "stopped", "failed", "interrupted".
const char* RunStateName(RunState state);

// What the service knows of a run besides its training files.
struct RunRecord {
  std::string run_id;
  RunState state = RunState::kRunning;
  std::string message;            // why it stopped or failed
  std::vector<std::string> args;  // `auvhunt train` flags, --out and --resume excluded
  std::string algorithm;
  std::string scenario;
  int episodes_target = 0;       // its budget: episodes, or (MAPPO) ...
  int64_t env_steps_target = 0;  // ... env-steps (0: the budget is in episodes)
  double wall_cap_s = 0.0;       // each session of it stops after this long (0: no cap)
  int workers = 1;               // its data-parallel ranks: the --max-runs slots it takes
  double created_unix_s = 0.0;
  // Who started it: OwnerOf(the caller's bearer token), "" on a service
  // without tokens. Other owners' calls do not see the run (NOT_FOUND).
  std::string owner;
};

// The owner a bearer token is recorded as: "sha256:" and the first 32 hex
// digits of the token's SHA-256 (the token itself is never written), "" for
// no token.
std::string OwnerOf(const std::string& token);

// What a run's training files say (metrics.csv, checkpoints/).
struct RunTally {
  int episodes = 0;  // rows of metrics.csv
  int64_t transitions = 0;
  int64_t updates = 0;
  int recent_episodes = 0;  // the last (up to) 100 rows
  double recent_success = 0.0;
  double recent_reward_per_step = 0.0;
  double updates_per_s = 0.0;  // over the recent rows
  double seconds_per_episode = 0.0;
  double seconds_per_env_step = 0.0;
  std::string newest_checkpoint;     // "" = none
  int64_t checkpoint_env_steps = 0;  // the env-steps its state.json counts
  // The curriculum level of the recent rows (their highest; -1: no level
  // column) and their share captured at an easier level ("level_capture").
  int level = -1;
  double recent_level_success = 0.0;
};

// Reads a run folder's tally; a folder without metrics.csv has an empty one.
RunTally ReadRunTally(const std::string& run_dir);

class RunStore {
 public:
  // The store under `root` (RUNS); Open() reads it.
  explicit RunStore(std::string root) : root_(std::move(root)) {}

  // Creates root/runs, root/demos and root/curricula, reads every run.json, and records the
  // runs found running as interrupted. INTERNAL naming the folder when it
  // cannot be made or read.
  absl::Status Open();

  // A fresh run id (run-000001, ...) whose folder is made.
  absl::StatusOr<std::string> NewRunId();

  // Writes `record` (atomically) and keeps it.
  absl::Status Put(const RunRecord& record);

  // NOT_FOUND naming run_id for an unknown run.
  absl::StatusOr<RunRecord> Get(const std::string& run_id) const;

  // Every run, in id order.
  std::vector<RunRecord> List() const;

  // Removes a run that is not running: its record and its folder (moved
  // out of runs/ first, so a kill midway leaves no half run; Open() removes
  // what such a kill left). Its id is never handed out again. NOT_FOUND
  // for an unknown run, FAILED_PRECONDITION for a running one.
  absl::Status Remove(const std::string& run_id);

  std::string RunDir(const std::string& run_id) const;
  std::string DemosDir() const { return root_ + "/demos"; }
  // The uploaded curriculum ladders.
  std::string CurriculaDir() const { return root_ + "/curricula"; }
  std::string root() const { return root_; }

 private:
  const std::string root_;
  mutable absl::Mutex mu_;
  std::map<std::string, RunRecord> runs_ ABSL_GUARDED_BY(mu_);
  int next_id_ ABSL_GUARDED_BY(mu_) = 1;
};

}  // namespace auvhunt::server

#endif  // AUVHUNT_SERVER_RUN_STORE_H_

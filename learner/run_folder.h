// The rules a training command follows before it writes into its run folder
// (docs/learner.md#run-folders): a folder that holds a run is continued only
// with --resume, or moved aside whole with --overwrite, never written over;
// --resume needs a checkpoint. Torch-free.
#ifndef AUVHUNT_LEARNER_RUN_FOLDER_H_
#define AUVHUNT_LEARNER_RUN_FOLDER_H_

#include <string>

#include "absl/status/statusor.h"

namespace auvhunt::learner {

// True when `dir` holds a training run: its `latest`, `checkpoints/`,
// `metrics.csv` or `state.json` (other files, such as those the learner
// service writes before it starts a run, do not count).
bool HoldsRun(const std::string& dir);

// What PrepareRunFolder did.
struct RunFolderPlan {
  bool resume = false;   // continue the run in the folder
  std::string moved_to;  // --overwrite: where the old run went ("" = nothing moved)
};

// Checks `dir` for a run that starts (`resume` false) or continues: refuses
// (FAILED_PRECONDITION naming --out, --resume and --overwrite) a new run into
// a folder that holds one, unless `overwrite`, which renames the folder to
// DIR.replaced-N (the first free N; one rename, so a kill leaves the old run
// whole under one name or the other) and leaves `dir` absent; refuses
// (FAILED_PRECONDITION naming --resume) a resume of a folder without a
// checkpoint, and --resume with --overwrite (INVALID_ARGUMENT). With
// `dry_run` it checks the same and moves nothing (train --check).
absl::StatusOr<RunFolderPlan> PrepareRunFolder(const std::string& dir, bool resume, bool overwrite,
                                               bool dry_run = false);

}  // namespace auvhunt::learner

#endif  // AUVHUNT_LEARNER_RUN_FOLDER_H_

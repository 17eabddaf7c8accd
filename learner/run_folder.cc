#include "learner/run_folder.h"

#include <cstdlib>
#include <filesystem>

#include "absl/strings/str_cat.h"
#include "learner/checkpoint.h"

namespace auvhunt::learner {
namespace fs = std::filesystem;

bool HoldsRun(const std::string& dir) {
  std::error_code ec;
  for (const char* name : {"latest", "checkpoints", "metrics.csv", "state.json"}) {
    if (fs::exists(fs::path(dir) / name, ec)) return true;
  }
  return false;
}

absl::StatusOr<RunFolderPlan> PrepareRunFolder(const std::string& dir, bool resume, bool overwrite,
                                               bool dry_run) {
  RunFolderPlan plan;
  plan.resume = resume;
  if (resume && overwrite) {
    return absl::InvalidArgumentError(
        "--overwrite: not with --resume (one continues the run, the "
        "other starts afresh)");
  }
  if (resume) {
    auto latest = LatestCheckpoint(dir);
    if (!latest.ok()) {
      return absl::FailedPreconditionError(
          absl::StrCat("--resume: ", dir, " holds no checkpoint to continue (",
                       latest.status().message(), "); start the run without --resume"));
    }
    return plan;
  }
  if (!HoldsRun(dir)) return plan;
  if (!overwrite) {
    return absl::FailedPreconditionError(absl::StrCat(
        "--out: ", dir,
        " holds a run (latest, checkpoints/, metrics.csv or state.json); "
        "continue it with --resume, or start afresh with --overwrite, which moves the old run "
        "to ",
        dir, ".replaced-N (nothing is deleted)"));
  }
  if (dry_run) return plan;
  fs::path base = fs::path(dir).lexically_normal();
  if (base.filename().empty()) base = base.parent_path();  // "run/" names "run"
  std::string target;
  std::error_code ec;
  for (int n = 1;; ++n) {
    target = absl::StrCat(base.string(), ".replaced-", n);
    if (!fs::exists(target, ec)) break;
  }
  fs::rename(dir, target, ec);
  if (ec) {
    return absl::InternalError(
        absl::StrCat("--overwrite: cannot move ", dir, " to ", target, ": ", ec.message()));
  }
  // A fault point for tests: a kill right after the move must lose nothing.
  if (const char* fault = std::getenv("AUVHUNT_FAULT");
      fault != nullptr && std::string(fault) == "overwrite-moved") {
    std::abort();
  }
  plan.moved_to = target;
  return plan;
}

}  // namespace auvhunt::learner

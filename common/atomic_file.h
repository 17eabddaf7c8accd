// Files that are either wholly written or not there: checkpoints, exported
// actors, trajectories, tables, the learner service's run records.
#ifndef AUVHUNT_COMMON_ATOMIC_FILE_H_
#define AUVHUNT_COMMON_ATOMIC_FILE_H_

#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"

namespace auvhunt {

// Writes `text` to path.tmp, then renames it over `path`: a reader sees the
// old file or the new one, never a part. INTERNAL naming the path on failure.
inline absl::Status WriteFileAtomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp);
    out << text;
    if (!out) return absl::InternalError(absl::StrCat(tmp, ": write failed"));
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) return absl::InternalError(absl::StrCat(path, ": rename failed: ", ec.message()));
  return absl::OkStatus();
}

}  // namespace auvhunt

#endif  // AUVHUNT_COMMON_ATOMIC_FILE_H_

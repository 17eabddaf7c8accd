// Guards for reading user-named files: only regular files, within a size
// limit, are read, so a FIFO cannot block a command, a device cannot feed it
// without end, and a huge file is refused before any byte is read.
#ifndef AUVHUNT_COMMON_FILE_GUARD_H_
#define AUVHUNT_COMMON_FILE_GUARD_H_

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <system_error>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace auvhunt {

// OK when `path` names a regular file (symlinks followed) of at most
// `max_bytes`. NOT_FOUND when it does not exist, INVALID_ARGUMENT for a
// directory, FIFO, socket or device, RESOURCE_EXHAUSTED over the limit; every
// message starts with `path` and says which `what` (e.g. "layout file") it
// was meant to be.
inline absl::Status CheckRegularFile(const std::string& path, uint64_t max_bytes,
                                     const std::string& what) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (ec || status.type() == fs::file_type::not_found) {
    return absl::NotFoundError(absl::StrCat(path, ": cannot open ", what));
  }
  if (status.type() == fs::file_type::directory) {
    return absl::InvalidArgumentError(absl::StrCat(path, ": is a directory, not a ", what));
  }
  if (status.type() != fs::file_type::regular) {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": is not a regular file (a FIFO, socket or device), not a ", what));
  }
  const uintmax_t size = fs::file_size(path, ec);
  if (ec) return absl::NotFoundError(absl::StrCat(path, ": cannot read the size of the ", what));
  if (size > max_bytes) {
    return absl::ResourceExhaustedError(
        absl::StrFormat("%s: the %s is %.1f MB, over the limit of %.1f MB", path, what,
                        size / 1048576.0, max_bytes / 1048576.0));
  }
  return absl::OkStatus();
}

// The whole text of `path` after CheckRegularFile passes (its errors as
// they are); NOT_FOUND when the file cannot be opened or read.
inline absl::StatusOr<std::string> ReadRegularFile(const std::string& path, uint64_t max_bytes,
                                                   const std::string& what) {
  if (absl::Status s = CheckRegularFile(path, max_bytes, what); !s.ok()) return s;
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::NotFoundError(absl::StrCat(path, ": cannot open ", what));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) return absl::NotFoundError(absl::StrCat(path, ": cannot read ", what));
  return text.str();
}

}  // namespace auvhunt

#endif  // AUVHUNT_COMMON_FILE_GUARD_H_

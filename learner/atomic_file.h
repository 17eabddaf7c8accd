// Files that are either wholly written or not there: what checkpoints and
// exported actors are made of.
#ifndef AUVHUNT_LEARNER_ATOMIC_FILE_H_
#define AUVHUNT_LEARNER_ATOMIC_FILE_H_

#include <string>

#include "absl/status/status.h"

namespace auvhunt::learner {

// Writes `text` to path.tmp, then renames it over `path`: a reader sees the
// old file or the new one, never a part. INTERNAL naming the path on failure.
absl::Status WriteFileAtomically(const std::string& path, const std::string& text);

}  // namespace auvhunt::learner

#endif  // AUVHUNT_LEARNER_ATOMIC_FILE_H_

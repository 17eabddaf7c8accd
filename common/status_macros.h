// Status helpers for code that returns absl::Status / absl::StatusOr.
// Debian's Abseil ships no status macros; these are the two the project uses.
#ifndef AUVHUNT_COMMON_STATUS_MACROS_H_
#define AUVHUNT_COMMON_STATUS_MACROS_H_

#include "absl/status/status.h"
#include "absl/status/statusor.h"

#define AUVHUNT_CONCAT_INNER_(a, b) a##b
#define AUVHUNT_CONCAT_(a, b) AUVHUNT_CONCAT_INNER_(a, b)

// Returns from the enclosing function when `expr` (an absl::Status) is not OK.
#define RETURN_IF_ERROR(expr)               \
  do {                                      \
    const ::absl::Status _status_ = (expr); \
    if (!_status_.ok()) return _status_;    \
  } while (0)

#define ASSIGN_OR_RETURN_IMPL_(tmp, lhs, expr) \
  auto tmp = (expr);                           \
  if (!tmp.ok()) return tmp.status();          \
  lhs = std::move(tmp).value()

// `lhs = value of expr` (an absl::StatusOr<T>), or return its error.
#define ASSIGN_OR_RETURN(lhs, expr) \
  ASSIGN_OR_RETURN_IMPL_(AUVHUNT_CONCAT_(_statusor_, __LINE__), lhs, expr)

#endif  // AUVHUNT_COMMON_STATUS_MACROS_H_

// Always-on invariant checks for programmer errors (not for bad input,
// which is reported with absl::Status). A failed check prints file and line
// and aborts.
#ifndef AUVHUNT_COMMON_CHECK_H_
#define AUVHUNT_COMMON_CHECK_H_

#include <cstdio>
#include <cstdlib>

#define AUVHUNT_CHECK(cond)                                                         \
  do {                                                                              \
    if (!(cond)) {                                                                  \
      std::fprintf(stderr, "%s:%d: check failed: %s\n", __FILE__, __LINE__, #cond); \
      std::abort();                                                                 \
    }                                                                               \
  } while (0)

#endif  // AUVHUNT_COMMON_CHECK_H_

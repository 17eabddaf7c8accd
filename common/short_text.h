// Text from a request as an error message quotes it: short enough that a
// megabyte of id, name or option is never echoed back whole.
#ifndef AUVHUNT_COMMON_SHORT_TEXT_H_
#define AUVHUNT_COMMON_SHORT_TEXT_H_

#include <cstddef>
#include <string>

#include "absl/strings/str_cat.h"

namespace auvhunt {

// `text` itself when it has at most `max_chars` bytes (a world's ids have
// 33, a run's fewer), else its first `max_chars` bytes, "…" and its length.
inline std::string ShortText(const std::string& text, size_t max_chars = 40) {
  if (text.size() <= max_chars) return text;
  return absl::StrCat(text.substr(0, max_chars), "… (", text.size(), " bytes)");
}

}  // namespace auvhunt

#endif  // AUVHUNT_COMMON_SHORT_TEXT_H_

// The first difference between two JSON documents, as a dotted path with
// both values: what sim::SpecDifference and runs::RunSpecDifference say.
#ifndef AUVHUNT_COMMON_JSON_DIFFERENCE_H_
#define AUVHUNT_COMMON_JSON_DIFFERENCE_H_

#include <string>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "nlohmann/json.hpp"

namespace auvhunt {

// The first place below `path` (keys in `a`'s order, then those only `b`
// has) where `a` and `b` differ: "episode.delay.latency is 2 there but 0
// here", "levels has 5 entries there but 6 here", "x is absent there but 1
// here"; "" when they agree everywhere outside the `ignored` dotted prefixes.
inline std::string JsonDifference(const nlohmann::ordered_json& a, const nlohmann::ordered_json& b,
                                  const std::string& path,
                                  const std::vector<std::string>& ignored) {
  using Json = nlohmann::ordered_json;
  for (const auto& prefix : ignored) {
    if (path == prefix || absl::StartsWith(path, prefix + ".") ||
        absl::StartsWith(path, prefix + "[")) {
      return "";
    }
  }
  if (a.is_object() && b.is_object()) {
    for (const auto& [key, value] : a.items()) {
      const std::string sub = path.empty() ? key : absl::StrCat(path, ".", key);
      const Json missing;
      std::string d = JsonDifference(value, b.contains(key) ? b.at(key) : missing, sub, ignored);
      if (!d.empty()) return d;
    }
    for (const auto& [key, value] : b.items()) {
      if (!a.contains(key)) {
        return JsonDifference(Json(), value, path.empty() ? key : absl::StrCat(path, ".", key),
                              ignored);
      }
    }
    return "";
  }
  if (a.is_array() && b.is_array() && a.size() == b.size()) {
    for (size_t i = 0; i < a.size(); ++i) {
      std::string d = JsonDifference(a[i], b[i], absl::StrCat(path, "[", i, "]"), ignored);
      if (!d.empty()) return d;
    }
    return "";
  }
  if (a == b) return "";
  if (a.is_array() && b.is_array()) {
    return absl::StrCat(path, " has ", a.size(), " entries there but ", b.size(), " here");
  }
  return absl::StrCat(path, " is ", a.is_null() ? "absent" : a.dump(), " there but ",
                      b.is_null() ? "absent" : b.dump(), " here");
}

}  // namespace auvhunt

#endif  // AUVHUNT_COMMON_JSON_DIFFERENCE_H_

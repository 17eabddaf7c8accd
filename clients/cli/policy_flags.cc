#include "clients/cli/policy_flags.h"

#include <cstdio>
#include <vector>

#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "sim/policy_names.h"

namespace auvhunt::cli {

std::string WithTodaysPolicyNames(const std::string& flag, const std::string& text) {
  std::vector<std::string> names = absl::StrSplit(text, ',');
  for (std::string& name : names) {
    const std::string note = sim::AliasNote(flag, name);
    if (note.empty()) continue;
    std::fprintf(stderr, "%s\n", note.c_str());
    name = sim::CanonicalPolicyName(name);
  }
  return absl::StrJoin(names, ",");
}

CLI::Option* ReadsEarlierPolicyNames(CLI::Option* option) {
  const std::string flag = option->get_name();
  return option->transform([flag](std::string text) { return WithTodaysPolicyNames(flag, text); },
                           "", "");
}

}  // namespace auvhunt::cli

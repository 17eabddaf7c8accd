#include "sim/policy_names.h"

#include "absl/strings/str_cat.h"

namespace auvhunt::sim {

std::vector<PolicyAlias> PolicyAliases() {
  return {
      {"scripted", "scripted-v1", "the first scripted hunters"},
      {"ompl", "ompl-v1", "the OMPL planner hunters on scripted-v1's ring"},
  };
}

std::string CanonicalPolicyName(const std::string& name) {
  for (const PolicyAlias& a : PolicyAliases()) {
    if (a.alias == name) return a.name;
  }
  return name;
}

std::string AliasNote(const std::string& flag, const std::string& name) {
  for (const PolicyAlias& a : PolicyAliases()) {
    if (a.alias != name) continue;
    return absl::StrCat("note: ", flag, " \"", name, "\" is the earlier name of ", a.name, " (",
                        a.what, "; the best hunters here are scripted-v2)");
  }
  return "";
}

}  // namespace auvhunt::sim

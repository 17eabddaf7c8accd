// The hunters' earlier names (docs/model.md#the-hunters-names). The first
// scripted hunters and the OMPL planner hunters on their ring were named
// "scripted" and "ompl"; they are "scripted-v1" and "ompl-v1" now, beside
// "scripted-v2" and "ompl-v2", so that a name says which hunters it is. The
// earlier names stay accepted wherever a name is read (flags, run specs,
// exported actors, the world service's config.expert) and mean what they
// meant; the commands say what a name given in its earlier form maps to.
#ifndef AUVHUNT_SIM_POLICY_NAMES_H_
#define AUVHUNT_SIM_POLICY_NAMES_H_

#include <string>
#include <vector>

namespace auvhunt::sim {

// An earlier name and the name it maps to.
struct PolicyAlias {
  std::string alias;  // e.g. "scripted"
  std::string name;   // e.g. "scripted-v1"
  std::string what;   // a few words on the hunters it names
};

// Every earlier name still accepted.
std::vector<PolicyAlias> PolicyAliases();

// `name` with an earlier name replaced by the one it maps to; any other
// name as it is.
std::string CanonicalPolicyName(const std::string& name);

// For an earlier name: "note: FLAG "scripted" is the earlier name of
// scripted-v1 (WHAT; the best hunters here are scripted-v2)"; "" for any
// other name.
std::string AliasNote(const std::string& flag, const std::string& name);

}  // namespace auvhunt::sim

#endif  // AUVHUNT_SIM_POLICY_NAMES_H_

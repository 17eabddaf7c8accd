// Flags that name hunters (--policy, --methods, --dagger, --residual,
// --guide) read the earlier names (sim/policy_names.h: scripted, ompl) as the
// names they map to, and say so on stderr once per name given.
#ifndef AUVHUNT_CLIENTS_CLI_POLICY_FLAGS_H_
#define AUVHUNT_CLIENTS_CLI_POLICY_FLAGS_H_

#include <CLI/CLI.hpp>
#include <string>

namespace auvhunt::cli {

// `text` (one name, or names separated by commas) with each earlier name
// replaced by the one it maps to; a note for each goes to stderr, naming
// `flag`.
std::string WithTodaysPolicyNames(const std::string& flag, const std::string& text);

// Adds that replacement to `option` (a flag's value as given is read with
// today's names). Returns `option`.
CLI::Option* ReadsEarlierPolicyNames(CLI::Option* option);

}  // namespace auvhunt::cli

#endif  // AUVHUNT_CLIENTS_CLI_POLICY_FLAGS_H_

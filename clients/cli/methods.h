// The hunters the commands run by name, in one table: the scripted variants
// (sim/scripted_policy.h), the OMPL hunters, random actions and trained
// actors. The table makes the policies, and writes the help texts and the
// "unknown name" errors of `run --policy`, `eval` / `compare --methods` and
// `demos --policy`, so a new method is entered once.
#ifndef AUVHUNT_CLIENTS_CLI_METHODS_H_
#define AUVHUNT_CLIENTS_CLI_METHODS_H_

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "clients/cli/env_stack.h"
#include "planning/planner_policy.h"
#include "sim/policy.h"

namespace auvhunt::cli {

// What a method is.
enum class MethodKind {
  kScripted,  // a scripted variant
  kPlanner,   // the OMPL hunters
  kRandom,    // uniform random actions
  kLearned,   // trained actors (run --policy learned --checkpoint, a run folder elsewhere)
};

// One named method.
struct MethodInfo {
  std::string name;
  MethodKind kind;
  std::string summary;  // a few words for help texts
};

// Every method, best first (scripted-v2), then the other scripted variants,
// ompl-v2, ompl-v1, random and learned. The earlier names (scripted, ompl;
// sim/policy_names.h) are not listed; the calls below read them as the names
// they map to.
std::vector<MethodInfo> Methods();

// "NAME (summary) | NAME (summary) | ..." over the methods of `kinds`, for a
// flag's help; the scripted-v2-without-PART ablations are folded into one
// entry.
std::string MethodHelp(const std::vector<MethodKind>& kinds);

// INVALID_ARGUMENT naming `flag` and `name` and listing the methods of
// `kinds` (`extra`, e.g. "or a run folder", appended).
absl::Status UnknownMethod(const std::string& flag, const std::string& name,
                           const std::vector<MethodKind>& kinds, const std::string& extra = "");

// The kind of method `name` when it is one of `kinds`; else UnknownMethod.
absl::StatusOr<MethodKind> MethodOfKinds(const std::string& name,
                                         const std::vector<MethodKind>& kinds,
                                         const std::string& flag, const std::string& extra = "");

// What some methods need besides their name.
struct MethodOptions {
  planning::PlannerPolicyConfig planner;  // ompl-v1, ompl-v2 (ompl-v2 closes as scripted-v2)
  uint64_t seed = 1;                      // random
  const LoadedActors* actors = nullptr;   // learned: required, checked against the stack
};

// The policy `name` for `stack`'s episodes; `*planner` (may be null) is set
// for the OMPL hunters. INVALID_ARGUMENT naming --policy for an unknown
// name, or for trained actors that cannot drive the stack.
absl::StatusOr<std::unique_ptr<sim::Policy>> MakePolicy(
    const std::string& name, const EnvStack& stack, const MethodOptions& options,
    planning::PlannerPolicy** planner = nullptr);

}  // namespace auvhunt::cli

#endif  // AUVHUNT_CLIENTS_CLI_METHODS_H_

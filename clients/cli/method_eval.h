// One method evaluated on one scenario under a protocol of
// docs/model.md#evaluation-protocols, whatever the method is: a scripted
// variant, the OMPL hunters, or trained actors in a run folder (adopting the
// episodes they were trained in). `auvhunt eval` and `auvhunt compare` evaluate
// through here, so a comparison's cell and the command a user would type for it
// give the same episodes.
#ifndef AUVHUNT_CLIENTS_CLI_METHOD_EVAL_H_
#define AUVHUNT_CLIENTS_CLI_METHOD_EVAL_H_

#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "clients/cli/env_stack.h"
#include "clients/cli/methods.h"
#include "planning/planner_policy.h"
#include "proto/security.h"
#include "sim/evaluation.h"

namespace auvhunt::cli {

// What to evaluate and how.
struct MethodEvalConfig {
  // A scripted variant (scripted-v2, scripted-v1, ...), ompl-v2 or ompl-v1, or a
  // run / checkpoint / actors folder.
  std::string method;
  std::string scenario = "test-a";  // as everywhere: a name, a file, gen:SEED:COUNT, a folder
  std::string protocol = "frozen";  // frozen | finetune (finetune: trained actors only)
  int episodes = 1000;
  int envs = 16;
  int threads = 1;
  std::string server;             // world servers ADDR[,ADDR]; empty = in-process
  wire::ClientSecurity security;  // with a server
  std::string backend = "auto";   // the worlds' back-end (StackConfig::backend)
  EpisodeFlags episode;           // trained actors: flags over their episode configuration
  // When set, the trajectory of episode `trajectory_episode` (sim/trajectory.h's
  // JSON) is written there; frozen episodes only.
  std::string trajectory_out;
  int trajectory_episode = 0;
};

// What came out.
struct MethodEvalResult {
  std::vector<sim::EpisodeSummary> episodes;  // in episode order (finetune: in end order)
  std::string scenario_name;                  // the scenario as tables name it
  std::string description;         // "scripted-v2" or "CHECKPOINT (sac trained on training)"
  std::vector<std::string> notes;  // what the user should be told (adopted fields)
};

// The kinds of method eval and compare take by name (beside run folders).
inline std::vector<MethodKind> ComparedKinds() {
  return {MethodKind::kScripted, MethodKind::kPlanner};
}

// Whether `method` names a folder of trained actors rather than a policy.
bool IsActorsFolder(const std::string& method);

// Evaluates `config.method` on `config.scenario`. The scripted and OMPL
// hunters do not learn: under `finetune` they run their frozen episodes (the
// same seeds and jitter) and say so in the notes. Errors name the method or
// the flag (INVALID_ARGUMENT, NOT_FOUND for a folder without actors,
// UNAVAILABLE for an unreachable server).
absl::StatusOr<MethodEvalResult> EvaluateMethod(const MethodEvalConfig& config,
                                                const sim::StepObserver& observer = {});

}  // namespace auvhunt::cli

#endif  // AUVHUNT_CLIENTS_CLI_METHOD_EVAL_H_

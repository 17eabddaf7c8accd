#include "clients/cli/demo_recording.h"

#include <algorithm>
#include <cstdio>
#include <memory>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "clients/cli/methods.h"
#include "common/status_macros.h"

namespace auvhunt::cli {

absl::StatusOr<learner::DemoSet> RecordDemoSet(StackConfig sc, const DemoRecording& r) {
  if (r.episodes < 1 || r.episodes > 100000) {
    return absl::InvalidArgumentError("--episodes: must be in [1, 100000]");
  }
  RETURN_IF_ERROR(
      MethodOfKinds(r.policy, {MethodKind::kScripted, MethodKind::kPlanner}, "--policy").status());
  sc.batch.num_envs = std::max(1, std::min(r.envs, r.episodes));
  sc.batch.seed = learner::kDemoSeed;
  sc.batch.layout_offset = 0;
  sc.batch.global_state = true;
  sc.batch.episode.jitter = true;
  ASSIGN_OR_RETURN(auto stack, BuildEnvStack(sc));
  const sim::EnvSpec& spec = stack->env()->spec();
  ASSIGN_OR_RETURN(std::unique_ptr<sim::Policy> policy, MakePolicy(r.policy, *stack, {}));
  if (!r.quiet) {
    std::fprintf(stderr, "recording %d episodes of the %s hunters on %s (seeds %llu + e) ...\n",
                 r.episodes, r.policy.c_str(), stack->scenario_name.c_str(),
                 static_cast<unsigned long long>(learner::kDemoSeed));
  }
  ASSIGN_OR_RETURN(auto episodes, learner::RecordDemos(stack->env(), policy.get(), r.episodes));
  learner::DemoSet demos;
  demos.header.spec = spec;
  demos.header.policy = r.policy;
  demos.header.scenario = stack->scenario_name;
  demos.header.predictor_from = r.predictor_from;
  demos.header.command = r.command;
  demos.episodes = std::move(episodes);
  return demos;
}

}  // namespace auvhunt::cli

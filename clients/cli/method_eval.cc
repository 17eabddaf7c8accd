#include "clients/cli/method_eval.h"

#include <algorithm>
#include <filesystem>

#include "absl/strings/str_cat.h"
#include "clients/cli/trajectory_saver.h"
#include "common/status_macros.h"
#include "learner/checkpoint.h"
#include "learner/exported_actor.h"
#include "learner/trainer.h"
#include "sim/ring_pursuit.h"
#include "sim/scripted_policy.h"

namespace auvhunt::cli {
namespace {

// The batch every method's episodes share: the protocol's seeds and jitter.
absl::Status BaseStack(const MethodEvalConfig& config, StackConfig* sc) {
  sc->scenario = config.scenario;
  sc->server = config.server;
  sc->security = config.security;
  sc->backend = config.backend;
  sc->batch.num_envs = std::max(1, std::min(config.envs, config.episodes));
  sc->batch.num_threads = std::max(0, config.threads - 1);
  if (!config.trajectory_out.empty()) {
    if (config.protocol != "frozen") {
      return absl::InvalidArgumentError(
          "--trajectory-out: only frozen episodes are recorded (--protocol frozen)");
    }
    if (config.trajectory_episode < 0 || config.trajectory_episode >= config.episodes) {
      return absl::InvalidArgumentError(
          absl::StrCat("--trajectory-episode: ", config.trajectory_episode, " is not among the ",
                       config.episodes, " episodes"));
    }
    sc->batch.keep_trajectories = LocalTrajectoriesToKeep(sc->batch.num_envs);
    sc->remote_keep_trajectories = RemoteTrajectoriesToKeep(sc->batch.num_envs);
  }
  return ApplyProtocol(config.protocol, &sc->batch);
}

// Runs `policy` for the episodes `config` asks, saving the trajectory asked for.
absl::StatusOr<std::vector<sim::EpisodeSummary>> RunAndRecord(const MethodEvalConfig& config,
                                                              const EnvStack& stack,
                                                              sim::Policy* policy,
                                                              const sim::StepObserver& observer) {
  TrajectorySaver saver(stack, config.trajectory_episode, config.trajectory_out);
  ASSIGN_OR_RETURN(auto episodes, sim::RunEpisodes(stack.env(), policy, config.episodes,
                                                   [&](const sim::BatchStep& s) {
                                                     if (!config.trajectory_out.empty()) saver(s);
                                                     if (observer) observer(s);
                                                   }));
  RETURN_IF_ERROR(saver.status());
  if (!config.trajectory_out.empty() && !saver.saved()) {
    return absl::InternalError(absl::StrCat("--trajectory-episode: episode ",
                                            config.trajectory_episode, " was not recorded"));
  }
  return episodes;
}

absl::StatusOr<MethodEvalResult> EvaluateBaseline(const MethodEvalConfig& config,
                                                  const sim::StepObserver& observer) {
  // It does not learn: its finetune episodes are its frozen ones.
  MethodEvalConfig frozen = config;
  frozen.protocol = "frozen";
  StackConfig sc;
  RETURN_IF_ERROR(BaseStack(frozen, &sc));
  RETURN_IF_ERROR(config.episode.Apply(&sc.batch.episode));
  sc.batch.episode.jitter = true;
  ASSIGN_OR_RETURN(auto stack, BuildEnvStack(sc));
  RETURN_IF_ERROR(
      MethodOfKinds(config.method, ComparedKinds(), "method", "or a run folder").status());
  ASSIGN_OR_RETURN(auto policy, MakePolicy(config.method, *stack, MethodOptions()));
  MethodEvalResult result;
  ASSIGN_OR_RETURN(result.episodes, RunAndRecord(frozen, *stack, policy.get(), observer));
  result.scenario_name = stack->scenario_name;
  result.description = config.method;
  if (config.protocol != "frozen") {
    result.description += " (does not learn: frozen episodes)";
    result.notes.push_back(absl::StrCat(config.method, " does not learn: under ", config.protocol,
                                        " it runs its frozen episodes"));
  }
  return result;
}

absl::StatusOr<MethodEvalResult> EvaluateActors(const MethodEvalConfig& config,
                                                const sim::StepObserver& observer) {
  ASSIGN_OR_RETURN(LoadedActors actors, LoadActors(config.method, config.episode));
  const learner::ActorInfo& info = actors.actor.info();
  StackConfig sc;
  RETURN_IF_ERROR(BaseStack(config, &sc));
  sc.batch.episode = actors.episode;
  RETURN_IF_ERROR(ApplyProtocol(config.protocol, &sc.batch));
  // A learned predictor keeps learning only under the finetune protocol.
  sc.predictor = info.predictor;
  sc.predictor_checkpoint = actors.checkpoint;
  sc.residual_base = info.residual_base;
  sc.residual_scale = info.residual_scale;
  sc.learn_predictor = config.protocol == "finetune";
  ASSIGN_OR_RETURN(auto stack, BuildEnvStack(sc));
  RETURN_IF_ERROR(CheckActorsServe(actors, *stack));
  MethodEvalResult result;
  result.scenario_name = stack->scenario_name;
  result.description =
      absl::StrCat(actors.checkpoint, " (", info.algorithm, " trained on ", info.scenario, ")");
  result.notes = actors.notes;
  if (config.protocol == "frozen") {
    learner::LearnedPolicy policy(actors.actor);
    ASSIGN_OR_RETURN(result.episodes, RunAndRecord(config, *stack, &policy, observer));
    return result;
  }
  ReportBlas(true);
  ASSIGN_OR_RETURN(learner::TrainConfig tc, learner::ReadTrainConfig(actors.checkpoint));
  tc.scenario = stack->scenario_name;
  tc.out_dir = config.method + "/finetune-" + stack->scenario_name;
  tc.episode = sc.batch.episode;
  tc.checkpoint_every = 0;
  tc.capture = stack->layout.capture;
  // A DAgger run keeps learning by its rule: its expert labels the test episodes.
  if (!tc.dagger.expert_name.empty()) {
    ASSIGN_OR_RETURN(tc.dagger.expert,
                     ScriptedByFlag("the checkpoint's dagger", tc.dagger.expert_name, *stack->env(),
                                    stack->layout.capture));
    result.notes.push_back(absl::StrCat("finetune: ", tc.dagger.expert_name,
                                        " labels the test episodes and the actors keep imitating"));
  }
  ASSIGN_OR_RETURN(auto trained,
                   learner::Finetune(stack->env(), actors.checkpoint, config.episodes, tc));
  result.episodes = std::move(trained.summaries);
  return result;
}

}  // namespace

bool IsActorsFolder(const std::string& method) {
  std::error_code ec;
  return std::filesystem::is_directory(method, ec);
}

absl::StatusOr<MethodEvalResult> EvaluateMethod(const MethodEvalConfig& config,
                                                const sim::StepObserver& observer) {
  if (config.episodes < 1) return absl::InvalidArgumentError("--episodes: must be >= 1");
  if (config.protocol != "frozen" && config.protocol != "finetune") {
    return absl::InvalidArgumentError(
        absl::StrCat("--protocol: unknown \"", config.protocol, "\" (frozen, finetune)"));
  }
  if (IsActorsFolder(config.method)) return EvaluateActors(config, observer);
  return EvaluateBaseline(config, observer);
}

}  // namespace auvhunt::cli

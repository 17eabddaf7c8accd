// The one composition root of the command line: every command that runs
// episodes (run, train, eval, predictors) describes them with the same
// episode flags and builds scenario → world → batch (in-process or on world
// servers) → the predictor slot its actors see through, here.
#ifndef AUVHUNT_CLIENTS_CLI_ENV_STACK_H_
#define AUVHUNT_CLIENTS_CLI_ENV_STACK_H_

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "clients/cli/episode_flags.h"
#include "geometry/layout.h"
#include "geometry/world.h"
#include "learner/exported_actor.h"
#include "learner/group_predictor.h"
#include "learner/predicting_env.h"
#include "remote/remote_batched_env.h"
#include "sim/local_batched_env.h"
#include "sim/residual_env.h"
#include "sim/scripted_policy.h"

namespace CLI {
class App;
class Option;
}  // namespace CLI

namespace auvhunt::cli {

// Applies evaluation protocol `protocol` to a batch: "frozen" (and
// "finetune", which evaluates the same episodes while learning) turn start
// jitter on and seed episode e with sim::kFrozenSeed + e
// (docs/model.md#evaluation-protocols); "" leaves the batch as it is.
// INVALID_ARGUMENT naming --protocol otherwise.
absl::Status ApplyProtocol(const std::string& protocol, sim::BatchConfig* batch);

// What to build.
struct StackConfig {
  // A scenario name or layout file, or a set of layouts the episodes cycle
  // through: "gen:SEED:COUNT" or a folder (geometry::LoadLayoutSet).
  std::string scenario = "training";
  std::string server;                // world servers ADDR[,ADDR]; empty = in-process
  wire::ClientSecurity security;     // with a server: TLS and bearer token
  bool streaming = false;            // with a server: step through StepStream
  int remote_keep_trajectories = 0;  // with a server: finished episodes kept for GetTrajectory
  sim::BatchConfig batch;
  // The worlds' back-end ("auto", "exact", "octree", "bullet";
  // geometry/sonar.h), in-process or on the world servers. Every back-end but
  // octree gives the same episodes.
  std::string backend = "auto";
  // The predictor slot between the batch and the policy ("hold" = none).
  std::string predictor = "hold";
  // Its learned model (ssig, mlp): given here (group.model), or loaded from
  // predictor_checkpoint; it keeps learning only with learn_predictor.
  learner::GroupPredictorUse group;
  std::string predictor_checkpoint;
  bool learn_predictor = false;
  // Residual hunters (sim::ResidualEnv) between the batch and the slot: the
  // scripted variant that acts on the world's view ("" = none) and the scale.
  std::string residual_base;
  double residual_scale = 0.3;
};

// The built environment; `env()` is what a policy or learner drives.
struct EnvStack {
  geometry::Layout layout;                                     // the first of `layouts`
  std::shared_ptr<const geometry::World> world;                // the first of `worlds`
  std::vector<geometry::Layout> layouts;                       // the scenario's set (often one)
  std::vector<std::shared_ptr<const geometry::World>> worlds;  // one per layout
  int64_t layout_offset = 0;  // episode e runs in worlds[(e + layout_offset) mod size]
  // What tables call the episodes' layouts: the layout's name, or the set's.
  std::string scenario_name;
  std::unique_ptr<sim::BatchedEnv> batch;
  sim::LocalBatchedEnv* local = nullptr;              // when in-process
  remote::RemoteBatchedEnv* remote = nullptr;         // when on servers
  std::unique_ptr<sim::ResidualEnv> residual;         // when residual_base is set
  std::unique_ptr<learner::PredictingEnv> predicted;  // when predictor != hold
  sim::BatchedEnv* env() const {
    if (predicted) return predicted.get();
    return residual ? static_cast<sim::BatchedEnv*>(residual.get()) : batch.get();
  }
};

// Builds the stack. Errors name the field or flag (scenario, config, predictor).
absl::StatusOr<std::unique_ptr<EnvStack>> BuildEnvStack(const StackConfig& config);

// Trained actors and the episodes they are to be run in.
struct LoadedActors {
  std::string checkpoint;  // the checkpoint folder
  learner::ExportedActor actor;
  // The checkpoint's episode configuration with the user's flags on top.
  sim::EpisodeConfig episode;
  // What the command should say: overridden fields, an older file read with
  // today's defaults.
  std::vector<std::string> notes;
};

// Loads the newest checkpoint of run or checkpoint folder `path` and adopts
// its episode and observation configuration (delay, channel, reward,
// observation variant, vehicle), applying only the flags the user passed.
absl::StatusOr<LoadedActors> LoadActors(const std::string& path, const EpisodeFlags& flags);

// The scripted variant `name` that flag `flag` asks for (a DAgger expert, a
// jump-start guide), acting on `env`'s episodes with the layout's capture
// rule; INVALID_ARGUMENT naming the flag for an unknown name.
absl::StatusOr<std::shared_ptr<sim::ScriptedPolicy>> ScriptedByFlag(
    const std::string& flag, const std::string& name, const sim::BatchedEnv& env,
    const geometry::CaptureSpec& capture);

// What a built world's geometry counts ("geometry: 24.56 MB counted (box
// grid: 10201 cells of 100.0 m, limit 67 MB)"), as validate and train print it.
std::string GeometryBytesText(const geometry::World& world);

// Applies the learners' CPU policy (learner/cpu_threads.h) and reports the
// BLAS library and its sgemm rate on stderr (unless `quiet`); warns, quiet
// or not, when it is slow.
void ReportBlas(bool quiet);

// OK when the actors can drive `stack` (hunters and observation fields as
// trained); INVALID_ARGUMENT naming the first mismatch and the scenario.
absl::Status CheckActorsServe(const LoadedActors& actors, const EnvStack& stack);

}  // namespace auvhunt::cli

#endif  // AUVHUNT_CLIENTS_CLI_ENV_STACK_H_

#include "clients/cli/env_stack.h"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <utility>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "common/status_macros.h"
#include "geometry/scenarios.h"
#include "learner/checkpoint.h"
#include "learner/cpu_threads.h"
#include "sim/evaluation.h"
#include "sim/scripted_policy.h"

namespace auvhunt::cli {

std::string GeometryBytesText(const geometry::World& world) {
  std::string text = absl::StrFormat("geometry: %.2f MB counted", world.memory_bytes() / 1e6);
  if (world.grid_cells() > 0) {
    absl::StrAppendFormat(&text, " (box grid: %d cells of %.1f m, limit %.0f MB)",
                          world.grid_cells(), world.grid_cell_m(),
                          world.options().max_grid_bytes / 1e6);
  }
  return text;
}

absl::Status ApplyProtocol(const std::string& protocol, sim::BatchConfig* batch) {
  if (protocol.empty()) return absl::OkStatus();
  if (protocol != "frozen" && protocol != "finetune") {
    return absl::InvalidArgumentError(
        absl::StrCat("--protocol: unknown \"", protocol, "\" (frozen, finetune)"));
  }
  batch->episode.jitter = true;
  batch->seed = sim::kFrozenSeed;
  return absl::OkStatus();
}

namespace {

// The scenario's layouts and their worlds into `stack`.
absl::Status BuildWorlds(const StackConfig& config, EnvStack* stack) {
  ASSIGN_OR_RETURN(stack->layouts, geometry::LoadLayoutSet(config.scenario));
  geometry::WorldOptions options;
  if (!geometry::ParseSonarBackend(config.backend, &options.sonar_backend)) {
    return absl::InvalidArgumentError(
        absl::StrCat("--backend: unknown \"", config.backend, "\" (auto, exact, octree, bullet)"));
  }
  for (const auto& layout : stack->layouts) {
    auto world = geometry::World::Build(layout, options);
    if (!world.ok() && absl::StrContains(world.status().message(), "sonar_backend:")) {
      return absl::InvalidArgumentError(
          absl::StrCat("--backend: ", world.status().message().substr(15)));
    }
    if (!world.ok()) return world.status();
    stack->worlds.push_back(*std::move(world));
  }
  stack->layout = stack->layouts.front();
  stack->layout_offset = config.batch.layout_offset;
  stack->world = stack->worlds.front();
  stack->scenario_name = stack->layouts.size() == 1 ? stack->layout.name : config.scenario;
  return absl::OkStatus();
}

// The batch on the world servers of config.server, into `stack`.
absl::Status BuildRemoteBatch(const StackConfig& config, EnvStack* stack) {
  const bool generated = geometry::IsGeneratedSetName(config.scenario);
  if (stack->layouts.size() > 1 && !generated) {
    return absl::InvalidArgumentError(absl::StrCat(
        "--server: a folder of layouts (", config.scenario,
        ") runs in-process only; name a generated set gen:SEED:COUNT, which the servers make "
        "themselves"));
  }
  remote::RemoteConfig rc;
  rc.servers = remote::SplitServers(config.server);
  if (generated) {
    rc.scenario = config.scenario;
  } else {
    rc.layout_json = geometry::LayoutToJson(stack->layout);
  }
  rc.batch = config.batch;
  rc.streaming = config.streaming;
  rc.keep_trajectories = config.remote_keep_trajectories;
  rc.security = config.security;
  rc.backend = config.backend == "auto" ? "" : config.backend;
  rc.on_reconnect = [](const std::string& line) {
    std::fprintf(stderr, "%s\n", line.c_str());
    std::fflush(stderr);
  };
  ASSIGN_OR_RETURN(auto remote, remote::RemoteBatchedEnv::Create(rc));
  stack->remote = remote.get();
  stack->batch = std::move(remote);
  return absl::OkStatus();
}

// The residual hunters and the predictor slot over the batch, into `stack`.
absl::Status AddDecorators(const StackConfig& config, EnvStack* stack) {
  sim::BatchedEnv* world_view = stack->batch.get();
  if (!config.residual_base.empty()) {
    sim::ResidualConfig rc;
    ASSIGN_OR_RETURN(auto variant,
                     sim::ScriptedVariant(config.residual_base, stack->layout.capture));
    rc.base = std::make_shared<sim::ScriptedPolicy>(world_view->spec(), variant);
    rc.base_name = config.residual_base;
    rc.scale = config.residual_scale;
    auto residual = sim::ResidualEnv::Create(world_view, rc);
    if (!residual.ok()) {
      return absl::InvalidArgumentError(absl::StrCat("--", residual.status().message()));
    }
    stack->residual = *std::move(residual);
    world_view = stack->residual.get();
  }
  if (config.predictor == "hold") return absl::OkStatus();
  learner::GroupPredictorUse group = config.group;
  group.learn = config.learn_predictor;
  if (!config.predictor_checkpoint.empty()) {
    ASSIGN_OR_RETURN(stack->predicted,
                     learner::PredictingEnv::ForCheckpoint(
                         world_view, config.predictor, config.predictor_checkpoint, group.learn));
  } else {
    ASSIGN_OR_RETURN(stack->predicted,
                     learner::PredictingEnv::Create(world_view, config.predictor, group));
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<std::unique_ptr<EnvStack>> BuildEnvStack(const StackConfig& config) {
  auto stack = std::make_unique<EnvStack>();
  RETURN_IF_ERROR(BuildWorlds(config, stack.get()));
  if (config.batch.episode.team_potential && !stack->layout.capture.gap_rule) {
    std::fprintf(stderr,
                 "note: --team-potential on %s: the layout has no gap rule, so the potential's "
                 "gap term is 0 (only the farthest hunter's margin counts)\n",
                 stack->layout.name.c_str());
  }
  if (config.server.empty()) {
    ASSIGN_OR_RETURN(auto local, sim::LocalBatchedEnv::Create(stack->worlds, config.batch));
    stack->local = local.get();
    stack->batch = std::move(local);
  } else {
    RETURN_IF_ERROR(BuildRemoteBatch(config, stack.get()));
  }
  RETURN_IF_ERROR(AddDecorators(config, stack.get()));
  return stack;
}

absl::StatusOr<LoadedActors> LoadActors(const std::string& path, const EpisodeFlags& flags) {
  ASSIGN_OR_RETURN(std::string checkpoint, learner::LatestCheckpoint(path));
  ASSIGN_OR_RETURN(learner::ExportedActor actor, learner::ExportedActor::Load(checkpoint));
  LoadedActors loaded{checkpoint, std::move(actor), {}, {}};
  const learner::ActorInfo& info = loaded.actor.info();
  loaded.episode = info.episode;
  // Layout fields come from the scenario, start jitter from the protocol.
  loaded.episode.max_steps = 0;
  loaded.episode.jitter = false;
  if (info.format == learner::kActorsFormatV1) {
    loaded.notes.push_back(absl::StrCat(
        checkpoint, "/actors.json is ", learner::kActorsFormatV1,
        ": its delay, channel, reward and observation variant are adopted, the rest of the "
        "episode configuration is today's default"));
  } else if (info.format == learner::kActorsFormatV2) {
    loaded.notes.push_back(absl::StrCat(checkpoint, "/actors.json is ", learner::kActorsFormatV2,
                                        ": its episodes are its environment spec's, as in ",
                                        learner::kActorsFormatV3, "; it records no run spec"));
  }
  RETURN_IF_ERROR(flags.Apply(&loaded.episode, "the checkpoint", &loaded.notes));
  return loaded;
}

absl::StatusOr<std::shared_ptr<sim::ScriptedPolicy>> ScriptedByFlag(
    const std::string& flag, const std::string& name, const sim::BatchedEnv& env,
    const geometry::CaptureSpec& capture) {
  if (!sim::IsScriptedVariant(name)) {
    return absl::InvalidArgumentError(
        absl::StrCat(flag, ": unknown \"", name,
                     "\" (none or a scripted variant: scripted-v2, scripted-v1, scripted-fit, "
                     "...)"));
  }
  ASSIGN_OR_RETURN(auto variant, sim::ScriptedVariant(name, capture));
  return std::make_shared<sim::ScriptedPolicy>(env.spec(), variant);
}

void ReportBlas(bool quiet) {
  learner::ApplyThreadPolicy(learner::ThreadPolicy{});
  const learner::BlasReport blas = learner::CheckBlas();
  if (blas.slow) {
    std::fprintf(stderr,
                 "WARNING: a 256^3 sgemm ran at %.1f GFLOP/s (< 50) with %s; training will be "
                 "slow. Either the CPU is busy or this is not OpenBLAS (scripts/setup.sh installs "
                 "libopenblas0-pthread).\n",
                 blas.gflops, blas.library.c_str());
  } else if (!quiet) {
    std::fprintf(stderr, "BLAS: %s, 256^3 sgemm %.1f GFLOP/s\n", blas.library.c_str(), blas.gflops);
  }
}

absl::Status CheckActorsServe(const LoadedActors& actors, const EnvStack& stack) {
  const absl::Status s = actors.actor.CheckCompatible(stack.env()->spec());
  if (s.ok()) return s;
  return absl::InvalidArgumentError(
      absl::StrCat(actors.checkpoint, " cannot drive ", stack.layout.name, ": ", s.message()));
}

}  // namespace auvhunt::cli

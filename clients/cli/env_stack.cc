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
namespace {

std::string WarmupName(sim::Warmup w) { return w == sim::Warmup::kHold ? "hold" : "true"; }

// Sets `*field` to `value` when `option` was passed, noting a change.
template <typename T>
void Override(const CLI::Option* option, const char* flag, const T& value, T* field,
              const std::string& adopted_from, std::vector<std::string>* overrides) {
  if (option == nullptr || option->count() == 0) return;
  if (!adopted_from.empty() && overrides != nullptr && !(*field == value)) {
    std::ostringstream note;
    note << std::boolalpha << flag << " " << value << " (" << adopted_from << " has " << *field
         << ")";
    overrides->push_back(note.str());
  }
  *field = value;
}

}  // namespace

void EpisodeFlags::Register(CLI::App* command, const sim::EpisodeConfig& defaults) {
  values_ = defaults;
  warmup_ = WarmupName(defaults.delay.warmup);
  reward_ = sim::RewardPresetName(defaults.reward);
  sim::DelayConfig& d = values_.delay;
  delay_ = command->add_option("--delay", d.latency, "acoustic latency L in steps")
               ->capture_default_str()
               ->check(CLI::Range(0, 100));
  update_period_ =
      command->add_option("--update-period", d.update_period, "collaborator update period in steps")
          ->capture_default_str()
          ->check(CLI::Range(1, 100));
  warmup_flag_ = command
                     ->add_option("--delay-warmup", warmup_,
                                  "collaborators before the first packet arrives: true | hold")
                     ->capture_default_str();
  loss_ = command
              ->add_option("--loss", d.loss_probability,
                           "acoustic packet loss probability per link, [0, 1)")
              ->capture_default_str();
  extra_latency_ = command
                       ->add_option("--extra-latency", d.extra_latency_max,
                                    "random extra latency per packet, uniform 0..N steps")
                       ->capture_default_str();
  reward_flag_ = command
                     ->add_option("--reward", reward_,
                                  "paper | shaped | progress | team (docs/model.md#rewards)")
                     ->capture_default_str();
  evader_velocity_ = command->add_flag(
      "--evader-velocity", values_.evader_velocity,
      "observation variant: the evader's horizontal velocity in the hunter's frame, from its "
      "two newest observations (2 more numbers per hunter)");
  ring_progress_ = command->add_flag(
      "--ring-progress", values_.ring_progress,
      "observation variant: the ring's closing progress as the scripted hunters' filter holds it "
      "(1 more number per hunter)");
  ring_gaps_ = command->add_flag(
      "--ring-gaps", values_.ring_gaps,
      "observation variant: the angles around the evader to the nearest collaborator on either "
      "side and the ring's largest gap (3 more numbers per hunter, docs/model.md#observation)");
  team_potential_ = command->add_flag(
      "--team-potential", values_.team_potential,
      "reward team: add the team capture margin (farthest hunter, bearing gap) to the potential");
  relative_bearing_ = command->add_flag("--relative-bearing", values_.relative_bearing,
                                        "observation variant: bearings relative to the heading "
                                        "(phi - psi)");
}

absl::Status EpisodeFlags::Apply(sim::EpisodeConfig* episode, const std::string& adopted_from,
                                 std::vector<std::string>* overrides) const {
  sim::DelayConfig& d = episode->delay;
  Override(delay_, "--delay", values_.delay.latency, &d.latency, adopted_from, overrides);
  Override(update_period_, "--update-period", values_.delay.update_period, &d.update_period,
           adopted_from, overrides);
  Override(loss_, "--loss", values_.delay.loss_probability, &d.loss_probability, adopted_from,
           overrides);
  Override(extra_latency_, "--extra-latency", values_.delay.extra_latency_max, &d.extra_latency_max,
           adopted_from, overrides);
  if (warmup_flag_ != nullptr && warmup_flag_->count() > 0) {
    if (warmup_ != "true" && warmup_ != "hold") {
      return absl::InvalidArgumentError("--delay-warmup: must be 'true' or 'hold'");
    }
    std::string now = WarmupName(d.warmup);
    Override(warmup_flag_, "--delay-warmup", warmup_, &now, adopted_from, overrides);
    d.warmup = now == "hold" ? sim::Warmup::kHold : sim::Warmup::kTrue;
  }
  if (reward_flag_ != nullptr && reward_flag_->count() > 0) {
    sim::RewardPreset preset;
    if (auto s = sim::ParseRewardPreset(reward_, &preset); !s.ok()) {
      return absl::InvalidArgumentError(absl::StrCat("--", s.message()));
    }
    std::string now = sim::RewardPresetName(episode->reward);
    Override(reward_flag_, "--reward", reward_, &now, adopted_from, overrides);
    episode->reward = preset;
  }
  Override(relative_bearing_, "--relative-bearing", values_.relative_bearing,
           &episode->relative_bearing, adopted_from, overrides);
  Override(evader_velocity_, "--evader-velocity", values_.evader_velocity,
           &episode->evader_velocity, adopted_from, overrides);
  Override(ring_progress_, "--ring-progress", values_.ring_progress, &episode->ring_progress,
           adopted_from, overrides);
  Override(ring_gaps_, "--ring-gaps", values_.ring_gaps, &episode->ring_gaps, adopted_from,
           overrides);
  Override(team_potential_, "--team-potential", values_.team_potential, &episode->team_potential,
           adopted_from, overrides);
  if (episode->team_potential && episode->reward != sim::RewardPreset::kTeam) {
    return absl::InvalidArgumentError("--team-potential: needs --reward team");
  }
  return absl::OkStatus();
}

std::string EpisodeFlags::WithFlag(const std::string& message) {
  static constexpr std::pair<const char*, const char*> kFlags[] = {
      {"episode.delay.latency", "--delay"},
      {"episode.delay.update_period", "--update-period"},
      {"episode.delay.warmup", "--delay-warmup"},
      {"episode.delay.loss_probability", "--loss"},
      {"episode.delay.extra_latency_max", "--extra-latency"},
      {"episode.reward", "--reward"},
      {"episode.relative_bearing", "--relative-bearing"},
      {"episode.team_potential", "--team-potential"},
      {"episode.evader_velocity", "--evader-velocity"},
      {"episode.ring_progress", "--ring-progress"},
      {"episode.ring_gaps", "--ring-gaps"}};
  for (const auto& [field, flag] : kFlags) {
    const size_t at = message.find(field);
    if (at != std::string::npos && message.compare(at + std::strlen(field), 4, " is ") == 0) {
      return absl::StrCat(message, " (", flag, ")");
    }
  }
  return message;
}

std::string GeometryBytesText(const geometry::World& world) {
  std::string text = absl::StrFormat("geometry: %.2f MB counted", world.memory_bytes() / 1e6);
  if (world.grid_cells() > 0) {
    absl::StrAppendFormat(&text, " (box grid: %d cells of %.1f m, limit %.0f MB)",
                          world.grid_cells(), world.grid_cell_m(),
                          world.options().max_grid_bytes / 1e6);
  }
  return text;
}

void AddBackendFlag(CLI::App* command, std::string* backend) {
  command
      ->add_option("--backend", *backend,
                   "the worlds' sonar and collision back-end: auto | exact | octree | bullet "
                   "(exact and bullet give the same episodes; auto picks bullet from 32 "
                   "obstacles)")
      ->capture_default_str();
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

absl::StatusOr<std::unique_ptr<EnvStack>> BuildEnvStack(const StackConfig& config) {
  auto stack = std::make_unique<EnvStack>();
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
  }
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
  if (config.predictor == "hold") return stack;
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
                     "\" (none or a scripted variant: scripted, scripted-fit, ...)"));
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

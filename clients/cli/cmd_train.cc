// `auvhunt train`: SAC hunters trained on in-process or remote worlds.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "clients/cli/commands.h"
#include "clients/cli/env_stack.h"
#include "clients/cli/learning_flags.h"
#include "clients/cli/server_flags.h"
#include "clients/cli/stop_signals.h"
#include "common/status_macros.h"
#include "geometry/scenarios.h"
#include "geometry/world.h"
#include "learner/checkpoint.h"
#include "learner/cpu_threads.h"
#include "learner/exported_actor.h"
#include "learner/group_predictor.h"
#include "learner/group_predictor_factory.h"
#include "learner/group_state.h"
#include "learner/predicting_env.h"
#include "learner/run_folder.h"
#include "learner/train_presets.h"
#include "learner/trainer.h"
#include "sim/evaluation.h"
#include "sim/scripted_policy.h"

namespace auvhunt::cli {
namespace {

struct TrainOptions {
  std::string algo = "sac";
  std::string scenario = "training";
  std::string layouts;           // a folder of layouts instead of --scenario
  std::string backend = "auto";  // the worlds' back-end (StackConfig::backend)
  std::optional<int> episodes;   // unset = the preset's (as every optional below)
  std::string out;
  bool resume = false;
  bool overwrite = false;  // move a run already in --out aside (never deleted)
  std::string preset = "cpu-budget";
  std::vector<std::string> leave_out;  // parts of the preset's recipe not applied
  std::string server;
  wire::ClientSecurity security;
  EpisodeFlags episode;
  uint64_t seed = 1;
  std::optional<int> envs;
  std::string critic;  // empty = the preset's (paper; bootstrap: central)
  std::string networks = "shared";
  std::optional<int> hidden;
  std::optional<double> max_minutes;
  int eval_every = 100;
  int eval_episodes = 200;  // milestone evaluations, docs/model.md#evaluation-protocols
  std::optional<double> updates_per_step;
  std::string predictor = "hold";
  std::optional<double> lr;  // the preset's: 3e-4
  std::optional<int> batch_size;
  std::optional<int> warmup;
  std::optional<double> initial_alpha;  // SacConfig's: 1.0
  // MADDPG's exploration noise: the first σ, the last, and the transitions
  // it falls over; each applies only when given (noise_given).
  double noise = 0.3;
  double noise_end = 0.05;
  int64_t noise_decay = 300000;
  bool noise_given[3] = {false, false, false};
  std::string guide = "none";     // jump-start guide: none | scripted
  int guide_steps = 200;          // its first handover step H
  std::string residual = "none";  // residual hunters' base: none | scripted | scripted-fit
  double residual_scale = 0.3;
  std::string dagger;  // DAgger's expert ("" = the preset's): none | a scripted variant
  std::string dagger_loss = "squared";       // DAgger's imitation loss: squared | likelihood
  std::string dagger_learner = "imitation";  // DAgger's learner: imitation | sac
  bool actor_input_norm = false;             // standardise the actors' input by the demos
  learner::PresetRecipe recipe;              // the preset's parts, set by RunTrain
  LearningFlags learning;
  bool quiet = false;
  bool check = false;  // set everything up, then exit without training
  // The on-policy learner (--algo mappo); unset = the preset's.
  std::string curriculum;  // "" = none | capture | a ladder file
  std::optional<int64_t> env_steps;
  std::optional<int> rollout_steps;
  std::optional<int> ppo_epochs;
  std::optional<int> minibatches;
  std::optional<double> clip;
  std::optional<double> entropy_coef;
  std::optional<int64_t> eval_every_steps;
};

// The jump-start guide `opt` asks for, acting on `env`'s episodes.
absl::Status AddGuide(const TrainOptions& opt, const sim::BatchedEnv& env,
                      const geometry::CaptureSpec& capture, learner::TrainConfig* tc) {
  if (opt.guide == "none") return absl::OkStatus();
  ASSIGN_OR_RETURN(tc->jump_start.guide, ScriptedByFlag("--guide", opt.guide, env, capture));
  const int max_steps = env.spec().max_steps;
  if (opt.guide_steps < 0 || opt.guide_steps > max_steps) {
    return absl::InvalidArgumentError(
        absl::StrCat("--guide-steps: must be in [0, ", max_steps, "] (the layout's max_steps)"));
  }
  tc->jump_start.guide_name = opt.guide;
  tc->jump_start.steps = opt.guide_steps;
  return absl::OkStatus();
}

// The DAgger expert: --dagger's, else the preset's.
std::string DaggerExpert(const TrainOptions& opt) {
  return opt.dagger.empty() ? opt.recipe.dagger_expert : opt.dagger;
}

// The DAgger expert `opt` asks for, labelling `env`'s episodes.
absl::Status AddDagger(const TrainOptions& opt, const sim::BatchedEnv& env,
                       const geometry::CaptureSpec& capture, learner::TrainConfig* tc) {
  const std::string expert = DaggerExpert(opt);
  if (expert == "none") return absl::OkStatus();
  ASSIGN_OR_RETURN(tc->dagger.expert, ScriptedByFlag("--dagger", expert, env, capture));
  if (opt.guide != "none") return absl::InvalidArgumentError("--dagger: not with --guide");
  if (opt.residual != "none") return absl::InvalidArgumentError("--dagger: not with --residual");
  tc->dagger.expert_name = expert;
  if (opt.dagger_loss != "squared" && opt.dagger_loss != "likelihood") {
    return absl::InvalidArgumentError(
        absl::StrCat("--dagger-loss: unknown \"", opt.dagger_loss, "\" (squared, likelihood)"));
  }
  tc->dagger.squared_error = opt.dagger_loss == "squared";
  if (opt.dagger_learner != "imitation" && opt.dagger_learner != "sac") {
    return absl::InvalidArgumentError(
        absl::StrCat("--dagger-learner: unknown \"", opt.dagger_learner, "\" (imitation, sac)"));
  }
  if (tc->dagger.sac && !(tc->demos.bc_weight > 0)) {
    return absl::InvalidArgumentError("--bc-weight: --dagger-learner sac needs a weight > 0");
  }
  return absl::OkStatus();
}

int Fail(const std::string& what, const absl::Status& status) {
  std::fprintf(stderr, "auvhunt %s: %s\n", what.c_str(), std::string(status.message()).c_str());
  return 2;
}

// The flag each field of the learner's config (learner::TrainConfig,
// SacConfig, MaddpgConfig, MappoConfig, the batch) is set by: the one table
// a library error's field is named by (the learner service maps the flag to
// options[flag] in turn). A new number of the config gets its row here.
constexpr std::pair<const char*, const char*> kFieldFlags[] = {
    {"episodes", "--episodes"},
    {"warmup_steps", "--warmup"},
    {"updates_per_step", "--updates-per-step"},
    {"eval_every", "--eval-every"},
    {"eval_episodes", "--eval-episodes"},
    {"max_wall_s", "--max-minutes"},
    {"seed", "--seed"},
    {"residual_scale", "--residual-scale"},
    {"num_envs", "--envs"},
    {"hidden", "--hidden"},
    {"batch_size", "--batch-size"},
    {"actor_lr", "--lr"},
    {"critic_lr", "--lr"},
    {"alpha_lr", "--lr"},
    {"lr", "--lr"},
    {"initial_alpha", "--initial-alpha"},
    {"target_entropy", "--target-entropy"},
    {"noise_start", "--noise"},
    {"noise_end", "--noise-end"},
    {"noise_decay_transitions", "--noise-decay"},
    {"env_steps", "--env-steps"},
    {"rollout_steps", "--rollout-steps"},
    {"epochs", "--ppo-epochs"},
    {"minibatches", "--minibatches"},
    {"clip", "--clip"},
    {"entropy_coef", "--entropy-coef"},
    {"eval_every_steps", "--eval-every-steps"},
    {"delay.loss_probability", "--loss"},
    {"delay.extra_latency_max", "--extra-latency"},
    {"delay.latency", "--delay"},
    {"delay.update_period", "--update-period"},
};

// An error about a field kFieldFlags holds ("num_envs: must be ..."), as
// one about its flag ("--envs: must be ..."); any other error unchanged.
absl::Status NamedByFlag(const absl::Status& status) {
  const std::string message(status.message());
  const std::string field = message.substr(0, message.find(':'));
  for (const auto& [name, flag] : kFieldFlags) {
    if (field == name) {
      return absl::Status(status.code(), absl::StrCat(flag, message.substr(field.size())));
    }
  }
  return status;
}

// A library error about a field ("hidden: must be ..."), as one about the
// flag that sets it ("--hidden: must be ..."); the learner's other fields are
// named as flags of the same name.
absl::Status AsFlag(const absl::Status& status) {
  if (status.ok()) return status;
  const absl::Status named = NamedByFlag(status);
  if (named.message() != status.message() || status.message().rfind("--", 0) == 0) return named;
  return absl::Status(status.code(), absl::StrCat("--", status.message()));
}

// --algo mappo's flags and --curriculum onto `tc`, refused for another learner
// where they only mean something to MAPPO.
absl::Status ApplyMappoFlags(const TrainOptions& opt, learner::TrainConfig* tc) {
  if (!opt.curriculum.empty()) {
    if (!opt.server.empty()) {
      return absl::InvalidArgumentError(
          "--curriculum: not with --server (the world service's wire does not carry an "
          "episode's difficulty); train in-process");
    }
    ASSIGN_OR_RETURN(auto ladder, learner::LoadCurriculum(opt.curriculum));
    tc->curriculum = std::make_shared<const learner::CurriculumConfig>(std::move(ladder));
  }
  const bool mappo = learner::IsOnPolicy(tc->algorithm);
  const std::pair<const char*, bool> given[] = {
      {"--env-steps", opt.env_steps.has_value()},
      {"--rollout-steps", opt.rollout_steps.has_value()},
      {"--ppo-epochs", opt.ppo_epochs.has_value()},
      {"--minibatches", opt.minibatches.has_value()},
      {"--clip", opt.clip.has_value()},
      {"--entropy-coef", opt.entropy_coef.has_value()},
      {"--eval-every-steps", opt.eval_every_steps.has_value()}};
  for (const auto& [flag, set] : given) {
    if (set && !mappo) {
      return absl::InvalidArgumentError(
          absl::StrCat(flag, ": the on-policy learner's (--algo mappo)"));
    }
  }
  if (!mappo) return absl::OkStatus();
  learner::MappoConfig& m = tc->mappo;
  if (opt.env_steps) m.env_steps = *opt.env_steps;
  if (opt.rollout_steps) m.rollout_steps = *opt.rollout_steps;
  if (opt.ppo_epochs) m.epochs = *opt.ppo_epochs;
  if (opt.minibatches) m.minibatches = *opt.minibatches;
  if (opt.clip) m.clip = *opt.clip;
  if (opt.entropy_coef) m.entropy_coef = *opt.entropy_coef;
  if (opt.eval_every_steps) m.eval_every_steps = *opt.eval_every_steps;
  if (opt.hidden) m.hidden = *opt.hidden;
  if (opt.lr) m.lr = *opt.lr;
  tc->sac.layout = learner::NetworkLayout::kShared;
  return AsFlag(m.Validate());
}

// MADDPG's flags onto `tc`: refused for another learner, and checked.
absl::Status ApplyMaddpgFlags(const TrainOptions& opt, learner::TrainConfig* tc) {
  const char* names[3] = {"--noise", "--noise-end", "--noise-decay"};
  const bool maddpg = learner::LearnerOf(tc->algorithm) == learner::Learner::kMaddpg;
  for (int k = 0; k < 3; ++k) {
    if (opt.noise_given[k] && !maddpg) {
      return absl::InvalidArgumentError(
          absl::StrCat(names[k], ": MADDPG's exploration noise (--algo maddpg)"));
    }
  }
  if (!maddpg) return absl::OkStatus();
  std::string entropy = opt.learning.EntropyFlagPassed();
  if (entropy.empty() && opt.initial_alpha) entropy = "--initial-alpha";
  if (!entropy.empty()) {
    return absl::InvalidArgumentError(absl::StrCat(
        entropy, ": SAC's entropy setting; maddpg's deterministic actors explore by --noise"));
  }
  if (opt.dagger_loss != "squared") {
    return absl::InvalidArgumentError(
        "--dagger-loss: maddpg's deterministic actors imitate by squared error only");
  }
  if (opt.noise_given[0]) tc->maddpg.noise_start = opt.noise;
  if (opt.noise_given[1]) tc->maddpg.noise_end = opt.noise_end;
  if (opt.noise_given[2]) tc->maddpg.noise_decay_transitions = opt.noise_decay;
  if (!(tc->maddpg.noise_start >= 0 && tc->maddpg.noise_start <= 1)) {
    return absl::InvalidArgumentError("--noise: σ must be in [0, 1]");
  }
  if (!(tc->maddpg.noise_end >= 0 && tc->maddpg.noise_end <= 1)) {
    return absl::InvalidArgumentError("--noise-end: σ must be in [0, 1]");
  }
  if (tc->maddpg.noise_decay_transitions < 0) {
    return absl::InvalidArgumentError("--noise-decay: must be >= 0");
  }
  return AsFlag(tc->maddpg.Validate());
}

// The trainer's configuration: the preset, then the flags given.
absl::StatusOr<learner::TrainConfig> MakeTrainConfig(const TrainOptions& opt, int* envs) {
  learner::TrainConfig tc;
  auto algorithm = learner::ParseAlgorithm(opt.algo);
  if (!algorithm.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("--algo: ", algorithm.status().message()));
  }
  tc.algorithm = *algorithm;
  tc.out_dir = opt.out;
  tc.resume = opt.resume;
  tc.seed = opt.seed;
  tc.progress = !opt.quiet;
  tc.eval_every = opt.eval_every;
  tc.eval_episodes = opt.eval_episodes;
  RETURN_IF_ERROR(AsFlag(learner::ApplyTrainPreset(opt.preset, &tc, envs)));
  if (opt.max_minutes) {
    // Left out, it is the preset's cap; given, a real one (0 would lift it).
    if (!(*opt.max_minutes > 0 && *opt.max_minutes <= 1e6)) {
      return absl::InvalidArgumentError(
          absl::StrCat("--max-minutes: must be in (0, 1e6] minutes, got ", *opt.max_minutes,
                       " (leave it out for the preset's cap)"));
    }
    tc.max_wall_s = *opt.max_minutes * 60;
  }
  learner::ApplyAlgorithmLearner(tc.algorithm, &tc);
  RETURN_IF_ERROR(ApplyMaddpgFlags(opt, &tc));
  RETURN_IF_ERROR(ApplyMappoFlags(opt, &tc));
  if (opt.episodes) tc.episodes = *opt.episodes;
  if (opt.envs) *envs = *opt.envs;
  if (opt.hidden) tc.sac.hidden = *opt.hidden;
  if (opt.updates_per_step) tc.updates_per_step = *opt.updates_per_step;
  if (opt.warmup) tc.warmup_steps = *opt.warmup;
  if (opt.lr) tc.sac.actor_lr = tc.sac.critic_lr = tc.sac.alpha_lr = *opt.lr;
  if (opt.batch_size) tc.sac.batch_size = *opt.batch_size;
  if (opt.initial_alpha) tc.sac.initial_alpha = *opt.initial_alpha;
  if (!opt.critic.empty()) {
    RETURN_IF_ERROR(AsFlag(learner::ParseCriticInput(opt.critic, &tc.sac.critic)));
  }
  tc.preset = learner::PresetLabel(opt.preset, opt.leave_out);
  tc.dagger.sac = DaggerExpert(opt) != "none" && opt.dagger_learner == "sac";
  tc.actor_input_norm = opt.actor_input_norm || opt.recipe.actor_input_norm;
  RETURN_IF_ERROR(opt.learning.ApplySac(&tc));
  RETURN_IF_ERROR(AsFlag(learner::ParseNetworkLayout(opt.networks, &tc.sac.layout)));
  auto predictor = learner::AlgorithmPredictor(tc.algorithm, opt.predictor);
  RETURN_IF_ERROR(AsFlag(predictor.status()));
  tc.predictor = *predictor;
  return tc;
}

// The learned predictor's model (ssig, mlp) for `hunters` hunters, or null.
absl::StatusOr<std::shared_ptr<learner::GroupPredictor>> MakeGroupModel(
    const std::string& predictor, int hunters, uint64_t seed) {
  if (!learner::PredictingEnv::IsLearned(predictor)) return nullptr;
  learner::GroupPredictorConfig gc;
  gc.kind = predictor;
  gc.state_dim = learner::kGroupNumbersPerHunter * hunters;
  gc.seed = seed;
  ASSIGN_OR_RETURN(auto model, learner::MakeGroupPredictor(gc));
  return std::shared_ptr<learner::GroupPredictor>(std::move(model));
}

void PrintTrainResult(const learner::TrainResult& result, const EnvStack& stack,
                      const std::string& predictor) {
  std::printf("episodes            %d%s\n", result.episodes,
              result.finished         ? ""
              : result.stop_requested ? " (stopped by a signal; resume with --resume)"
                                      : " (stopped by --max-minutes; resume with --resume)");
  std::printf("transitions         %lld\n", static_cast<long long>(result.env_steps));
  std::printf("updates             %lld\n", static_cast<long long>(result.updates));
  std::printf("first success       %s\n",
              result.first_success_episode < 0
                  ? "none"
                  : absl::StrFormat("episode %d", result.first_success_episode).c_str());
  std::printf(
      "training success    %.1f %% (95%% CI %.1f–%.1f %%) over this session's %d episodes\n",
      100 * result.success.rate, 100 * result.success.low, 100 * result.success.high,
      result.success.trials);
  std::printf("wall time           %.1f min (all sessions %.1f min)\n", result.wall_s / 60,
              result.total_wall_s / 60);
  if (result.guide_handover >= 0) {
    std::printf("guide handover      step %d at the end\n", result.guide_handover);
  }
  if (stack.predicted == nullptr) return;
  const learner::PredictionStats& ps = stack.predicted->stats();
  std::printf(
      "predictor error     %.2f m (mean collaborator position error the policy saw, "
      "age >= 1, %lld estimates)\n",
      ps.mean_position_error(), static_cast<long long>(ps.position_error_count));
  const auto& model = stack.predicted->model();
  if (model == nullptr) return;
  std::printf(
      "predictor %-9s %lld predictions, %.1f %% accepted, %lld training pairs, %lld "
      "minibatches\n",
      predictor.c_str(), static_cast<long long>(ps.predictions), 100 * ps.acceptance(),
      static_cast<long long>(ps.pairs_added), static_cast<long long>(model->num_train_steps()));
}

// INVALID_ARGUMENT naming --demos when the preset's recipe refuses a demo
// file given or requires one not given.
absl::Status CheckPresetDemos(const TrainOptions& opt, const learner::PresetRecipe& recipe) {
  using Demos = learner::PresetRecipe::Demos;
  if (recipe.demos == Demos::kRefused && !opt.learning.demos_file().empty()) {
    return absl::InvalidArgumentError(
        "--demos: the preset's demos are left out (--leave-out demos)");
  }
  if (recipe.demos == Demos::kRequired && opt.learning.demos_file().empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat("--demos: preset ", opt.preset,
                     " clones a demo file (auvhunt demos --policy scripted-v2 ...; "
                     "or --leave-out demos)"));
  }
  return absl::OkStatus();
}

// --residual and --residual-scale: residual hunters on a scripted base.
absl::Status ApplyResidual(const TrainOptions& opt, StackConfig* sc, learner::TrainConfig* tc) {
  if (opt.residual == "none") return absl::OkStatus();
  if (!sim::IsScriptedVariant(opt.residual)) {
    return absl::InvalidArgumentError(
        absl::StrCat("--residual: unknown \"", opt.residual,
                     "\" (none or a scripted variant: scripted, scripted-v2, scripted-fit, ...)"));
  }
  if (!(opt.residual_scale > 0 && opt.residual_scale <= 1)) {
    return absl::InvalidArgumentError("--residual-scale: must be in (0, 1]");
  }
  if (!opt.learning.demos_file().empty()) {
    return absl::InvalidArgumentError(
        "--demos: not with --residual (a demo file holds no base actions)");
  }
  sc->residual_base = tc->residual_base = opt.residual;
  sc->residual_scale = tc->residual_scale = opt.residual_scale;
  tc->sac.zero_actor_head = true;
  return absl::OkStatus();
}

// The run's first line: what is trained, on what, with which settings.
void PrintTrainHeader(const TrainOptions& opt, const learner::TrainConfig& tc,
                      const StackConfig& sc, int envs) {
  const sim::DelayConfig& d = sc.batch.episode.delay;
  const std::string channel =
      absl::StrFormat("delay L=%d (loss %g, extra latency 0..%d), predictor %s", d.latency,
                      d.loss_probability, d.extra_latency_max, tc.predictor);
  if (learner::IsOnPolicy(tc.algorithm)) {
    std::fprintf(stderr,
                 "training mappo from scratch on %s: %lld env-steps in rollouts of %d envs x %d "
                 "steps, %d epochs x %d minibatches, hidden %d, curriculum %s, preset %s, "
                 "reward %s%s, %s -> %s\n",
                 tc.scenario.c_str(), static_cast<long long>(tc.mappo.env_steps), envs,
                 tc.mappo.rollout_steps, tc.mappo.epochs, tc.mappo.minibatches, tc.mappo.hidden,
                 tc.curriculum ? tc.curriculum->name.c_str() : "none", opt.preset.c_str(),
                 sim::RewardPresetName(sc.batch.episode.reward),
                 sc.batch.episode.team_potential ? " + team potential" : "", channel.c_str(),
                 opt.out.c_str());
    return;
  }
  std::fprintf(stderr,
               "training %s on %s: %d episodes, %d envs, preset %s, reward %s, %s, critic %s, "
               "networks %s, hidden %d -> %s\n",
               opt.algo.c_str(), tc.scenario.c_str(), tc.episodes, envs, opt.preset.c_str(),
               sim::RewardPresetName(sc.batch.episode.reward), channel.c_str(),
               learner::CriticInputName(tc.sac.critic), opt.networks.c_str(), tc.sac.hidden,
               opt.out.c_str());
}

// The layouts a run trains on: --layouts' folder or the scenario's set.
absl::StatusOr<std::vector<geometry::Layout>> LoadTrainLayouts(const TrainOptions& opt) {
  if (opt.layouts.empty()) return geometry::LoadLayoutSet(opt.scenario);
  std::error_code error;
  if (!std::filesystem::is_directory(opt.layouts, error)) {
    return absl::InvalidArgumentError(
        absl::StrCat("--layouts: \"", opt.layouts, "\" is not a readable folder"));
  }
  auto layouts = geometry::LoadLayoutSet(opt.layouts);
  if (!layouts.ok()) {
    return absl::Status(layouts.status().code(),
                        absl::StrCat("--layouts: ", layouts.status().message()));
  }
  return layouts;
}

// The training stack of `scenario`, whose first layout is `layout`: the
// episodes (the preset's `episode`, the flags, the algorithm's), their seeds
// (a resume keeps its own), and the predictor slot with its learned model;
// what `tc` records of them is written there.
absl::StatusOr<StackConfig> TrainStack(const TrainOptions& opt, const std::string& scenario,
                                       const geometry::Layout& layout,
                                       const sim::EpisodeConfig& episode, int envs,
                                       learner::TrainConfig* tc) {
  StackConfig sc;
  sc.scenario = scenario;
  sc.server = opt.server;
  sc.security = opt.security;
  sc.backend = opt.backend;
  sc.batch.num_envs = envs;
  sc.batch.seed = learner::TrainingEpisodeSeed(opt.seed);
  if (opt.resume) {
    // A resumed run keeps its episodes' seeds (those before the disjoint rule too).
    if (auto base = learner::CheckpointEpisodeSeedBase(opt.out, opt.seed); base.ok()) {
      sc.batch.seed = *base;
    }
  }
  tc->episode_seed_base = sc.batch.seed;
  tc->capture = layout.capture;
  sc.batch.global_state = true;
  sc.batch.episode = episode;
  RETURN_IF_ERROR(opt.episode.Apply(&sc.batch.episode));
  learner::ApplyAlgorithm(tc->algorithm, &sc.batch.episode);
  sc.batch.episode.jitter = true;
  tc->episode = sc.batch.episode;
  if (opt.resume) {
    auto next = learner::CheckpointNextEpisode(opt.out);
    if (next.ok()) {
      sc.batch.seed += *next;
      sc.batch.layout_offset = *next;
    }
  }
  ASSIGN_OR_RETURN(
      auto model, MakeGroupModel(tc->predictor, static_cast<int>(layout.hunters.size()), opt.seed));
  tc->group_predictor = model;
  sc.predictor = tc->predictor;
  sc.group.model = model;
  sc.learn_predictor = true;
  return sc;
}

int RunTrain(TrainOptions opt) {
  StopSignals stop;  // SIGTERM / Ctrl-C: checkpoint, then stop
  sim::EpisodeConfig episode;
  episode.reward = learner::PresetReward(opt.preset);
  auto recipe = learner::ApplyPresetRecipe(opt.preset, opt.leave_out, &episode);
  if (!recipe.ok()) return Fail("train", AsFlag(recipe.status()));
  opt.recipe = *recipe;
  if (auto s = CheckPresetDemos(opt, *recipe); !s.ok()) return Fail("train", s);
  int envs = 8;
  auto tc = MakeTrainConfig(opt, &envs);
  if (!tc.ok()) return Fail("train", tc.status());
  auto folder = learner::PrepareRunFolder(opt.out, opt.resume, opt.overwrite, opt.check);
  if (!folder.ok()) return Fail("train", folder.status());
  if (!folder->moved_to.empty()) {
    std::fprintf(stderr, "--overwrite: the run in %s was moved to %s\n", opt.out.c_str(),
                 folder->moved_to.c_str());
  }
  const std::string scenario = opt.layouts.empty() ? opt.scenario : opt.layouts;
  auto layouts = LoadTrainLayouts(opt);
  if (!layouts.ok()) return Fail("train", layouts.status());
  const geometry::Layout* layout = &layouts->front();
  tc->scenario = layouts->size() == 1 ? layout->name : scenario;
  auto stack = TrainStack(opt, scenario, *layout, episode, envs, &*tc);
  if (!stack.ok()) return Fail("train", stack.status());
  StackConfig& sc = *stack;
  if (tc->actor_input_norm && opt.learning.demos_file().empty()) {
    return Fail("train", absl::InvalidArgumentError(
                             "--actor-input-norm: needs --demos (the standardisation is the "
                             "demos' moments)"));
  }
  if (auto s = ApplyResidual(opt, &sc, &*tc); !s.ok()) return Fail("train", s);
  auto train = BuildEnvStack(sc);
  if (!train.ok()) return Fail("train", NamedByFlag(train.status()));
  if (auto s = AddGuide(opt, *(*train)->env(), (*train)->layout.capture, &*tc); !s.ok())
    return Fail("train", s);
  if (auto s = AddDagger(opt, *(*train)->env(), (*train)->layout.capture, &*tc); !s.ok())
    return Fail("train", s);
  if (auto s = opt.learning.LoadDemos((*train)->env()->spec(), &*tc); !s.ok()) {
    return Fail("train", s);
  }
  StackConfig ec = sc;
  ec.server.clear();
  ec.batch.num_envs = std::min(20, std::max(1, opt.eval_episodes));
  ec.learn_predictor = false;  // evaluations use the model as it is, without feeding it
  ec.batch.layout_offset = 0;
  if (auto s = ApplyProtocol("frozen", &ec.batch); !s.ok()) return Fail("train", s);
  auto eval = BuildEnvStack(ec);
  if (!eval.ok()) return Fail("train", eval.status());
  if (auto s = AsFlag(tc->Validate()); !s.ok()) return Fail("train", s);
  if (opt.check) {
    // The learner service reads the budget from this line.
    const std::string cap =
        tc->max_wall_s > 0 ? absl::StrFormat(", at most %g min", tc->max_wall_s / 60) : "";
    if (learner::IsOnPolicy(tc->algorithm)) {
      std::printf("ok: %s on %s, %lld env-steps%s\n", opt.algo.c_str(), tc->scenario.c_str(),
                  static_cast<long long>(tc->mappo.env_steps), cap.c_str());
    } else {
      std::printf("ok: %s on %s, %d episodes%s\n", opt.algo.c_str(), tc->scenario.c_str(),
                  tc->episodes, cap.c_str());
    }
    return 0;
  }
  tc->stop_requested = [&stop] { return stop.requested(); };
  ReportBlas(opt.quiet);
  PrintTrainHeader(opt, *tc, sc, envs);
  if ((*train)->world != nullptr) {
    std::fprintf(stderr, "%s\n", GeometryBytesText(*(*train)->world).c_str());
  }
  if (tc->dagger.active()) {
    std::fprintf(stderr, "DAgger: %s labels every observation of the learner's episodes; %s\n",
                 tc->dagger.expert_name.c_str(),
                 tc->dagger.sac ? "SAC with the labels as its cloning target"
                                : "the actors imitate, the critics are not trained");
  }
  auto result = learner::IsOnPolicy(tc->algorithm)
                    ? learner::TrainOnPolicy((*train)->env(), (*eval)->env(), *tc)
                    : learner::Train((*train)->env(), (*eval)->env(), *tc);
  if (!result.ok()) return Fail("train", result.status());
  PrintTrainResult(*result, **train, tc->predictor);
  return 0;
}

// The flags that make the scripted hunters help a learner: jump-start,
// residual, DAgger and the actors' input standardisation
// (docs/model.md#learning-from-the-scripted-hunters).
void AddScriptedHelpFlags(CLI::App* train, TrainOptions* t) {
  train
      ->add_option("--guide", t->guide,
                   "jump-start: none | a scripted variant (scripted, scripted-v2, scripted-fit, "
                   "...: it acts "
                   "for the first --guide-steps steps of each training episode, "
                   "docs/model.md#learning-from-the-scripted-hunters)")
      ->capture_default_str();
  train
      ->add_option("--guide-steps", t->guide_steps,
                   "the guide's first handover step H, in [0, max_steps]; it drops by 20 each "
                   "time 60 % of the last 100 training episodes capture")
      ->capture_default_str();
  train
      ->add_option(
          "--residual", t->residual,
          "residual hunters: none | a scripted variant (scripted, scripted-v2, ...; action = "
          "clip(base + scale*actor); the actor also sees the base's action; "
          "docs/model.md#learning-from-the-scripted-hunters)")
      ->capture_default_str();
  train->add_option("--residual-scale", t->residual_scale, "the residual's scale, in (0, 1]")
      ->capture_default_str();
  train->add_option("--dagger", t->dagger,
                    "imitation with expert relabelling: none | a scripted variant (the "
                    "expert labels every observation of the learner's own episodes; the actors "
                    "imitate the labels by --dagger-loss; no critics, no warm-up; default: the "
                    "preset's, none but for bootstrap-dagger)");
  train
      ->add_option("--dagger-loss", t->dagger_loss,
                   "squared (error of tanh(mean) to the label, likelihood for the spread) | "
                   "likelihood (log pi(label) alone, as cloning)")
      ->capture_default_str();
  train
      ->add_option("--dagger-learner", t->dagger_learner,
                   "imitation (the actors only imitate) | sac (SAC on the executed actions, the "
                   "labels the target of the Q-filtered cloning term on every row, weight "
                   "--bc-weight annealed over --bc-anneal-episodes)")
      ->capture_default_str();
  train->add_flag("--actor-input-norm", t->actor_input_norm,
                  "standardise the actors' input by the demos' mean and standard deviation "
                  "(floored at 0.05) before pretraining; needs --demos");
}

// The on-policy learner's flags (--algo mappo) and the curriculum.
void AddMappoFlags(CLI::App* train, TrainOptions* t) {
  train->add_option("--curriculum", t->curriculum,
                    "capture (the default ladder: levels from 1 hunter within 40 m of a half-speed "
                    "evader from starts at 0.3 of their distance up to the scenario's rule) | a "
                    "ladder file (JSON, docs/learner.md#curriculum); training only, evaluations "
                    "use the scenario's rule");
  train->add_option("--env-steps", t->env_steps,
                    "mappo: the budget in env-steps (default: the "
                    "preset's, 20 M)");
  train->add_option("--rollout-steps", t->rollout_steps,
                    "mappo: steps of every env per rollout (default 128)");
  train->add_option("--ppo-epochs", t->ppo_epochs, "mappo: passes over each rollout (default 5)");
  train->add_option("--minibatches", t->minibatches, "mappo: minibatches per pass (default 4)");
  train->add_option("--clip", t->clip, "mappo: the ratio's clip epsilon (default 0.2)");
  train->add_option("--entropy-coef", t->entropy_coef,
                    "mappo: weight of the Gaussian's entropy (default 0.001)");
  train->add_option("--eval-every-steps", t->eval_every_steps,
                    "mappo: env-steps between milestone evaluations of --eval-episodes frozen "
                    "full-task episodes (default 500000; 0 = none)");
}

}  // namespace

void AddTrainCommands(CLI::App* app, int* exit_code) {
  auto t = std::make_shared<TrainOptions>();
  auto* train =
      app->add_subcommand("train", "Train SAC or MADDPG hunters (checkpoints are resumable)");
  train
      ->add_option("--algo", t->algo,
                   "sac | sac-oracle (no delay) | s4ac (sac + ssig) | maddpg (deterministic "
                   "actors with exploration noise, joint critics) | mappo (on-policy PPO for the "
                   "team, shared actor, central value; preset mappo; docs/learner.md#mappo)")
      ->capture_default_str();
  train
      ->add_option("--scenario", t->scenario,
                   "scenario name or layout file, or a set: gen:SEED:COUNT or a folder of "
                   "layouts (episode e trains on layout e mod COUNT)")
      ->capture_default_str();
  train
      ->add_option("--layouts", t->layouts,
                   "a folder of layouts to train across (its *.json sorted by name; same "
                   "volume, hunter count, max_steps and capture rule), instead of --scenario")
      ->excludes("--scenario");
  train->add_option("--episodes", t->episodes, "training episodes (default: the preset's)");
  train
      ->add_option(
          "--out", t->out,
          "run folder (metrics.csv, eval.csv, checkpoints/, best/: the best milestone's actors)")
      ->required();
  train->add_flag("--resume", t->resume,
                  "continue from the run folder's latest checkpoint (refused when it has none)");
  train->add_flag("--overwrite", t->overwrite,
                  "start afresh in a run folder that holds a run: the old one is moved to "
                  "OUT.replaced-N, never deleted (without --resume or --overwrite such a folder "
                  "is refused)");
  CLI::Option* preset_flag =
      train
          ->add_option("--preset", t->preset,
                       "cpu-budget | paper | bootstrap (cpu-budget sizes with the fixes of "
                       "docs/model.md#learning-from-the-scripted-hunters: "
                       "central critic with LayerNorm, entropy target -1.5 without backup, reward "
                       "team; meant with --demos) | bootstrap-dagger (bootstrap with DAgger on "
                       "scripted-v2, --relative-bearing --evader-velocity --actor-input-norm, "
                       "hidden 256, demo share 0.25, 4000 episodes, 45 min; needs --demos) | mappo "
                       "(--algo mappo's default: 64 envs, rollouts of 128 steps, 20 M env-steps, "
                       "120 min, reward team with --team-potential)")
          ->capture_default_str();
  train
      ->add_option("--leave-out", t->leave_out,
                   "parts of bootstrap-dagger not applied, comma-separated: dagger | demos | "
                   "evader-velocity | relative-bearing | input-norm (the leave-one-out rows)")
      ->delimiter(',');
  train->add_option("--server", t->server, "train in worlds of auvhunt-world servers ADDR[,ADDR]");
  AddBackendFlag(train, &t->backend);
  AddServerSecurityFlags(train, &t->security);
  train->add_option("--seed", t->seed, "seed of networks, sampling and episodes")
      ->capture_default_str();
  train->add_option("--envs", t->envs, "episodes stepped together (default: the preset's)");
  train->add_option("--critic", t->critic,
                    "paper (all actions) | independent | central (normalised global state "
                    "from the hunter's side + all actions) | joint (all observations + all "
                    "actions; maddpg's default) | global (the global state + all actions); "
                    "default: the preset's");
  train->add_option("--networks", t->networks, "loop | ensemble | shared")->capture_default_str();
  train->add_option("--hidden", t->hidden, "hidden units per layer (default: the preset's)");
  train->add_option("--max-minutes", t->max_minutes,
                    "stop with a checkpoint after this long (SIGTERM or Ctrl-C also stop with "
                    "one)");
  sim::EpisodeConfig train_defaults;
  train_defaults.reward = sim::RewardPreset::kShaped;
  t->episode.Register(train, train_defaults);
  train->add_option("--eval-every", t->eval_every, "episodes between frozen evaluations (0 = none)")
      ->capture_default_str();
  train
      ->add_option("--eval-episodes", t->eval_episodes,
                   "frozen episodes per evaluation (no guide, no demos)")
      ->capture_default_str();
  train->add_option("--updates-per-step", t->updates_per_step,
                    "gradient updates per transition (default: the preset's)");
  train->add_option("--warmup", t->warmup, "random-action transitions before updates");
  train
      ->add_option("--predictor", t->predictor,
                   "the observation's predictor slot: hold | dead_reckoning | kalman | mlp | "
                   "ssig | oracle")
      ->capture_default_str();
  train->add_option("--lr", t->lr, "Adam learning rate of actors, critics and alpha");
  train->add_option("--batch-size", t->batch_size, "minibatch size");
  train->add_option("--initial-alpha", t->initial_alpha, "initial entropy temperature (default 1)");
  CLI::Option* noise_flags[3] = {
      train
          ->add_option("--noise", t->noise,
                       "maddpg: the exploration noise's first sigma, in [0, 1]")
          ->capture_default_str(),
      train
          ->add_option("--noise-end", t->noise_end,
                       "maddpg: its sigma after --noise-decay transitions, in [0, 1]")
          ->capture_default_str(),
      train
          ->add_option("--noise-decay", t->noise_decay,
                       "maddpg: transitions over which sigma falls linearly")
          ->capture_default_str()};
  AddScriptedHelpFlags(train, t.get());
  t->learning.Register(train);
  train->add_flag("-q,--quiet", t->quiet, "no progress lines");
  train->add_flag("--check", t->check,
                  "set the run up (flags, scenario, demos, servers) and exit without training: "
                  "exit status 0 when it would start");
  AddMappoFlags(train, t.get());
  train->callback([=]() {
    for (int k = 0; k < 3; ++k) t->noise_given[k] = noise_flags[k]->count() > 0;
    if (t->algo == "mappo" && preset_flag->count() == 0) t->preset = "mappo";
    *exit_code = RunTrain(*t);
  });
}

}  // namespace auvhunt::cli

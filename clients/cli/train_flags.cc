#include "clients/cli/train_flags.h"

#include <CLI/CLI.hpp>
#include <filesystem>
#include <utility>

#include "absl/strings/str_cat.h"
#include "clients/cli/policy_flags.h"
#include "common/status_macros.h"
#include "geometry/scenarios.h"
#include "learner/algorithm.h"
#include "learner/curriculum.h"
#include "learner/train_config.h"
#include "sim/scripted_policy.h"

namespace auvhunt::cli {
namespace {

// The flag each field of the learner's configuration (learner::TrainConfig,
// SacConfig, MaddpgConfig, MappoConfig, the batch) and of a run spec's stack
// is set by, without the spec's section ("learner.sac.", "stack.", ...): the
// one table a library error's field is named by (the learner service maps
// the flag to options[flag] in turn). A new field gets its row here.
constexpr std::pair<const char*, const char*> kFieldFlags[] = {
    {"scenario", "--scenario"},
    {"backend", "--backend"},
    {"algorithm", "--algo"},
    {"episodes", "--episodes"},
    {"warmup_steps", "--warmup"},
    {"updates_per_step", "--updates-per-step"},
    {"eval_every", "--eval-every"},
    {"eval_episodes", "--eval-episodes"},
    {"max_wall_s", "--max-minutes"},
    {"seed", "--seed"},
    {"residual_base", "--residual"},
    {"residual_scale", "--residual-scale"},
    {"num_envs", "--envs"},
    {"hidden", "--hidden"},
    {"batch_size", "--batch-size"},
    {"actor_lr", "--lr"},
    {"critic_lr", "--lr"},
    {"alpha_lr", "--lr"},
    {"lr", "--lr"},
    {"layout", "--networks"},
    {"critic", "--critic"},
    {"critic_layer_norm", "--critic-layer-norm"},
    {"entropy_backup", "--no-entropy-backup"},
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
    {"checkpoint_every_steps", "--checkpoint-every-steps"},
    {"delay.loss_probability", "--loss"},
    {"delay.extra_latency_max", "--extra-latency"},
    {"delay.latency", "--delay"},
    {"delay.update_period", "--update-period"},
    {"predictor", "--predictor"},
    {"guide", "--guide"},
    {"guide_steps", "--guide-steps"},
    {"dagger_expert", "--dagger"},
    {"dagger_squared_error", "--dagger-loss"},
    {"dagger_sac", "--dagger-learner"},
    {"demos", "--demos"},
    {"demo_fraction", "--demo-fraction"},
    {"actor_input_norm", "--actor-input-norm"},
};

// The run spec's sections, stripped before a field is looked up.
constexpr const char* kSections[] = {"learner.sac.", "learner.maddpg.", "learner.mappo.",
                                     "learner.",     "stack.",          "episode."};

// The DAgger expert: --dagger's, else the preset's.
std::string DaggerExpert(const TrainFlagValues& opt, const learner::PresetRecipe& recipe) {
  return opt.dagger.empty() ? recipe.dagger_expert : opt.dagger;
}

// A library error about a field ("hidden: must be ..."), as one about the
// flag that sets it ("--hidden: must be ..."); the learner's other fields are
// named as flags of the same name.
absl::Status AsFlag(const absl::Status& status) {
  return AsTrainFlag(status, /*dash_unknown=*/true);
}

// --algo mappo's flags and --curriculum onto `tc`, refused for another learner
// where they only mean something to MAPPO.
absl::Status ApplyMappoFlags(const TrainFlagValues& opt, bool remote, learner::TrainConfig* tc) {
  if (!opt.curriculum.empty()) {
    if (remote) {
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
      {"--eval-every-steps", opt.eval_every_steps.has_value()},
      {"--checkpoint-every-steps", opt.checkpoint_every_steps.has_value()}};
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
  if (opt.checkpoint_every_steps) m.checkpoint_every_steps = *opt.checkpoint_every_steps;
  if (opt.hidden) m.hidden = *opt.hidden;
  if (opt.lr) m.lr = *opt.lr;
  tc->sac.layout = learner::NetworkLayout::kShared;
  return AsFlag(m.Validate());
}

// MADDPG's flags onto `tc`: refused for another learner, and checked.
absl::Status ApplyMaddpgFlags(const TrainFlagValues& opt, learner::TrainConfig* tc) {
  const std::pair<const char*, bool> given[] = {{"--noise", opt.noise.has_value()},
                                                {"--noise-end", opt.noise_end.has_value()},
                                                {"--noise-decay", opt.noise_decay.has_value()}};
  const bool maddpg = learner::LearnerOf(tc->algorithm) == learner::Learner::kMaddpg;
  for (const auto& [flag, set] : given) {
    if (set && !maddpg) {
      return absl::InvalidArgumentError(
          absl::StrCat(flag, ": MADDPG's exploration noise (--algo maddpg)"));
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
  if (opt.noise) tc->maddpg.noise_start = *opt.noise;
  if (opt.noise_end) tc->maddpg.noise_end = *opt.noise_end;
  if (opt.noise_decay) tc->maddpg.noise_decay_transitions = *opt.noise_decay;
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
absl::StatusOr<learner::TrainConfig> MakeTrainConfig(const TrainFlagValues& opt,
                                                     const learner::PresetRecipe& recipe,
                                                     const std::string& preset, bool remote,
                                                     int* envs) {
  learner::TrainConfig tc;
  auto algorithm = learner::ParseAlgorithm(opt.algo);
  if (!algorithm.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("--algo: ", algorithm.status().message()));
  }
  tc.algorithm = *algorithm;
  tc.seed = opt.seed;
  tc.eval_every = opt.eval_every;
  tc.eval_episodes = opt.eval_episodes;
  RETURN_IF_ERROR(AsFlag(learner::ApplyTrainPreset(preset, &tc, envs)));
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
  RETURN_IF_ERROR(ApplyMappoFlags(opt, remote, &tc));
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
  tc.preset = learner::PresetLabel(preset, opt.leave_out);
  tc.dagger.sac = DaggerExpert(opt, recipe) != "none" && opt.dagger_learner == "sac";
  tc.actor_input_norm = opt.actor_input_norm || recipe.actor_input_norm;
  RETURN_IF_ERROR(
      opt.learning.ApplySac(&tc, recipe.demos == learner::PresetRecipe::Demos::kRecorded));
  RETURN_IF_ERROR(AsFlag(learner::ParseNetworkLayout(opt.networks, &tc.sac.layout)));
  auto predictor = learner::AlgorithmPredictor(tc.algorithm, opt.predictor);
  RETURN_IF_ERROR(AsFlag(predictor.status()));
  tc.predictor = *predictor;
  return tc;
}

// INVALID_ARGUMENT naming --demos when the preset's recipe refuses a demo
// file given or requires one not given.
absl::Status CheckPresetDemos(const TrainFlagValues& opt, const std::string& preset,
                              const learner::PresetRecipe& recipe) {
  using Demos = learner::PresetRecipe::Demos;
  if (recipe.demos == Demos::kRefused && !opt.learning.demos_file().empty()) {
    return absl::InvalidArgumentError(
        "--demos: the preset's demos are left out (--leave-out demos)");
  }
  if (recipe.demos == Demos::kRequired && opt.learning.demos_file().empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat("--demos: preset ", preset,
                     " clones a demo file (auvhunt demos --policy scripted-v2 ...; "
                     "or --leave-out demos)"));
  }
  return absl::OkStatus();
}

// --residual and --residual-scale: residual hunters on a scripted base.
absl::Status ApplyResidual(const TrainFlagValues& opt, learner::TrainConfig* tc) {
  if (opt.residual == "none") return absl::OkStatus();
  if (!sim::IsScriptedVariant(opt.residual)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "--residual: unknown \"", opt.residual,
        "\" (none or a scripted variant: scripted-v2, scripted-v1, scripted-fit, ...)"));
  }
  if (!(opt.residual_scale > 0 && opt.residual_scale <= 1)) {
    return absl::InvalidArgumentError("--residual-scale: must be in (0, 1]");
  }
  if (!opt.learning.demos_file().empty()) {
    return absl::InvalidArgumentError(
        "--demos: not with --residual (a demo file holds no base actions)");
  }
  tc->residual_base = opt.residual;
  tc->residual_scale = opt.residual_scale;
  tc->sac.zero_actor_head = true;
  return absl::OkStatus();
}

// --guide, --dagger and their settings, checked against each other.
absl::Status CheckScriptedHelp(const TrainFlagValues& opt, const learner::PresetRecipe& recipe,
                               const learner::TrainConfig& tc) {
  if (DaggerExpert(opt, recipe) == "none") return absl::OkStatus();
  if (opt.guide != "none") return absl::InvalidArgumentError("--dagger: not with --guide");
  if (opt.residual != "none") return absl::InvalidArgumentError("--dagger: not with --residual");
  if (opt.dagger_loss != "squared" && opt.dagger_loss != "likelihood") {
    return absl::InvalidArgumentError(
        absl::StrCat("--dagger-loss: unknown \"", opt.dagger_loss, "\" (squared, likelihood)"));
  }
  if (opt.dagger_learner != "imitation" && opt.dagger_learner != "sac") {
    return absl::InvalidArgumentError(
        absl::StrCat("--dagger-learner: unknown \"", opt.dagger_learner, "\" (imitation, sac)"));
  }
  if (tc.dagger.sac && !(tc.demos.bc_weight > 0)) {
    return absl::InvalidArgumentError("--bc-weight: --dagger-learner sac needs a weight > 0");
  }
  return absl::OkStatus();
}

// The flags that make the scripted hunters help a learner: jump-start,
// residual, DAgger and the actors' input standardisation
// (docs/model.md#learning-from-the-scripted-hunters).
void AddScriptedHelpFlags(CLI::App* train, TrainFlagValues* t) {
  ReadsEarlierPolicyNames(
      train->add_option("--guide", t->guide,
                        "jump-start: none | a scripted variant (scripted-v2, scripted-v1, "
                        "scripted-fit, ...: it acts for the first --guide-steps steps of each "
                        "training episode, docs/model.md#learning-from-the-scripted-hunters)"))
      ->capture_default_str();
  train
      ->add_option("--guide-steps", t->guide_steps,
                   "the guide's first handover step H, in [0, max_steps]; it drops by 20 each "
                   "time 60 % of the last 100 training episodes capture")
      ->capture_default_str();
  ReadsEarlierPolicyNames(
      train->add_option(
          "--residual", t->residual,
          "residual hunters: none | a scripted variant (scripted-v2, scripted-v1, ...; action = "
          "clip(base + scale*actor); the actor also sees the base's action; "
          "docs/model.md#learning-from-the-scripted-hunters)"))
      ->capture_default_str();
  train->add_option("--residual-scale", t->residual_scale, "the residual's scale, in (0, 1]")
      ->capture_default_str();
  ReadsEarlierPolicyNames(
      train->add_option("--dagger", t->dagger,
                        "imitation with expert relabelling: none | a scripted variant (the "
                        "expert labels every observation of the learner's own episodes; the actors "
                        "imitate the labels by --dagger-loss; no critics, no warm-up; default: the "
                        "preset's, none but for bootstrap-dagger)"));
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
void AddMappoFlags(CLI::App* train, TrainFlagValues* t) {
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
  train->add_option("--checkpoint-every-steps", t->checkpoint_every_steps,
                    "mappo: env-steps between checkpoints (default 500000; 0 = only at the end)");
}

// The scenario, the learner and its sizes.
void AddLearnerFlags(CLI::App* train, TrainFlagValues* t, CLI::Option** preset_flag) {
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
  *preset_flag =
      train
          ->add_option(
              "--preset", t->preset,
              "what to train with; measured success frozen on `training` over 1000 episodes "
              "(RESULTS.md): teacher (the recipe that captures: DAgger on scripted-v2, which "
              "also records the run's own 200 demonstrations unless --demos is given; "
              "--relative-bearing --evader-velocity --actor-input-norm, hidden 256, up to 4000 "
              "episodes or 45 min; 95.0 / 94.0 / 87.2 % on three seeds in 45 min) | "
              "cpu-budget (SAC from scratch within 75 min: 0 %) | paper (the paper's Table 1 "
              "sizes: 0 %) | bootstrap (cpu-budget sizes with the fixes of "
              "docs/model.md#learning-from-the-scripted-hunters: central critic with LayerNorm, "
              "entropy target -1.5 without backup, reward team; meant with --demos) | "
              "bootstrap-dagger (bootstrap with the teacher's parts, needs --demos; 78.7 and "
              "82.6 % at 1000 episodes, 18-19 min) | mappo (--algo mappo's default, from "
              "scratch: 64 envs, rollouts of 128 steps, 20 M env-steps, 120 min, reward team "
              "with --team-potential; 0 % on the full task with the default ladder, 25.5 % on one "
              "seed with scenarios/ladders/capture-k5.json and --lr 5e-5 from its six-hunter "
              "rung)")
          ->capture_default_str();
  train
      ->add_option("--leave-out", t->leave_out,
                   "parts of bootstrap-dagger not applied, comma-separated: dagger | demos | "
                   "evader-velocity | relative-bearing | input-norm (the leave-one-out rows)")
      ->delimiter(',');
  AddBackendFlag(train, &t->backend);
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
}

// The milestone evaluations, the update cadence and the optimisers.
void AddUpdateFlags(CLI::App* train, TrainFlagValues* t) {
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
  train->add_option("--noise", t->noise,
                    "maddpg: the exploration noise's first sigma, in [0, 1] (default 0.3)");
  train->add_option("--noise-end", t->noise_end,
                    "maddpg: its sigma after --noise-decay transitions, in [0, 1] (default 0.05)");
  train->add_option("--noise-decay", t->noise_decay,
                    "maddpg: transitions over which sigma falls linearly (default 300000)");
}

}  // namespace

void TrainFlags::Register(CLI::App* train) {
  AddLearnerFlags(train, &values_, &preset_flag_);
  sim::EpisodeConfig train_defaults;
  train_defaults.reward = sim::RewardPreset::kShaped;
  values_.episode.Register(
      train, train_defaults,
      "default shaped (team with the presets bootstrap, bootstrap-dagger, "
      "teacher and mappo): the paper's terms with a potential on the distance to the "
      "evader, which learns where the paper's sparse terms gave nothing; run "
      "and compare score hand-written hunters on paper, trained ones on "
      "their own");
  AddUpdateFlags(train, &values_);
  AddScriptedHelpFlags(train, &values_);
  values_.learning.Register(train);
  AddMappoFlags(train, &values_);
}
absl::StatusOr<runs::RunSpec> TrainFlags::Resolve(bool remote) const {
  const TrainFlagValues& opt = values_;
  // --algo mappo's preset is mappo, unless --preset is given.
  const std::string preset =
      opt.algo == "mappo" && (preset_flag_ == nullptr || preset_flag_->count() == 0) ? "mappo"
                                                                                     : opt.preset;
  sim::EpisodeConfig episode;
  episode.reward = learner::PresetReward(preset);
  auto recipe = learner::ApplyPresetRecipe(preset, opt.leave_out, &episode);
  if (!recipe.ok()) return AsFlag(recipe.status());
  RETURN_IF_ERROR(CheckPresetDemos(opt, preset, *recipe));
  int envs = 8;
  ASSIGN_OR_RETURN(learner::TrainConfig tc, MakeTrainConfig(opt, *recipe, preset, remote, &envs));
  RETURN_IF_ERROR(opt.episode.Apply(&episode));
  learner::ApplyAlgorithm(tc.algorithm, &episode);
  episode.jitter = true;
  const bool records_demos =
      recipe->demos == learner::PresetRecipe::Demos::kRecorded && opt.learning.demos_file().empty();
  if (tc.actor_input_norm && opt.learning.demos_file().empty() && !records_demos) {
    return absl::InvalidArgumentError(
        "--actor-input-norm: needs --demos (the standardisation is the demos' moments)");
  }
  RETURN_IF_ERROR(ApplyResidual(opt, &tc));
  RETURN_IF_ERROR(CheckScriptedHelp(opt, *recipe, tc));
  if (!opt.layouts.empty()) {
    std::error_code error;
    if (!std::filesystem::is_directory(opt.layouts, error)) {
      return absl::InvalidArgumentError(
          absl::StrCat("--layouts: \"", opt.layouts, "\" is not a readable folder"));
    }
    // Named by this flag here (the spec holds the folder as its scenario).
    if (auto layouts = geometry::LoadLayoutSet(opt.layouts); !layouts.ok()) {
      return absl::Status(layouts.status().code(),
                          absl::StrCat("--layouts: ", layouts.status().message()));
    }
  }
  runs::RunSpec spec;
  spec.scenario = opt.layouts.empty() ? opt.scenario : opt.layouts;
  spec.backend = opt.backend;
  spec.num_envs = envs;
  spec.episode = episode;
  spec.learner = runs::LearnerSpecOf(tc);
  runs::StackSpec& st = spec.stack;
  st.predictor = tc.predictor;
  st.residual_base = tc.residual_base;
  st.residual_scale = tc.residual_scale;
  st.guide = opt.guide == "none" ? "" : opt.guide;
  st.guide_steps = opt.guide_steps;
  st.guide_drop = tc.jump_start.drop;
  st.guide_window = tc.jump_start.window;
  st.guide_drop_success = tc.jump_start.drop_success;
  const std::string expert = DaggerExpert(opt, *recipe);
  st.dagger_expert = expert == "none" ? "" : expert;
  st.dagger_squared_error = st.dagger_expert.empty() || opt.dagger_loss == "squared";
  st.dagger_sac = tc.dagger.sac;
  st.demos = opt.learning.demos_file();
  if (records_demos) st.record_demos_with = st.dagger_expert;
  st.demo_fraction = tc.demos.fraction;
  st.pretrain_actor_steps = tc.demos.pretrain_actor_steps;
  st.pretrain_critic_steps = tc.demos.pretrain_critic_steps;
  st.bc_weight = tc.demos.bc_weight;
  st.bc_anneal_episodes = tc.demos.bc_anneal_episodes;
  st.actor_input_norm = tc.actor_input_norm;
  if (tc.curriculum) spec.curriculum = *tc.curriculum;
  RETURN_IF_ERROR(AsTrainFlag(spec.Validate()));
  return spec;
}

absl::Status AsTrainFlag(const absl::Status& status, bool dash_unknown) {
  if (status.ok()) return status;
  const std::string message(status.message());
  if (message.rfind("--", 0) == 0) return status;
  std::string field = message.substr(0, message.find(':'));
  const std::string rest = message.substr(field.size());
  for (const char* section : kSections) {
    if (field.rfind(section, 0) == 0) {
      field = field.substr(std::string(section).size());
      break;
    }
  }
  for (const auto& [name, flag] : kFieldFlags) {
    if (field == name) return absl::Status(status.code(), absl::StrCat(flag, rest));
  }
  if (!dash_unknown) return status;
  return absl::Status(status.code(), absl::StrCat("--", message));
}

absl::StatusOr<runs::RunSpec> RunSpecOfTrainArgs(const std::vector<std::string>& args,
                                                 bool remote) {
  CLI::App train("train");
  TrainFlags flags;
  flags.Register(&train);
  // CLI11 parses a reversed argument vector.
  std::vector<std::string> reversed(args.rbegin(), args.rend());
  try {
    train.parse(reversed);
  } catch (const CLI::ParseError& e) {
    return absl::InvalidArgumentError(e.what());
  }
  return flags.Resolve(remote);
}
}  // namespace auvhunt::cli

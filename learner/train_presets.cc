#include "learner/train_presets.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "common/status_macros.h"

namespace auvhunt::learner {

absl::Status TrainConfig::Validate() const {
  // Every number, range and finiteness, named by its field (the CLI names
  // the flag that sets it).
  if (episodes < 1 || episodes > 100000000) {
    return absl::InvalidArgumentError(
        absl::StrCat("episodes: must be in [1, 100000000], got ", episodes));
  }
  if (warmup_steps < 0 || warmup_steps > 100000000) {
    return absl::InvalidArgumentError(
        absl::StrCat("warmup_steps: must be in [0, 100000000], got ", warmup_steps));
  }
  if (eval_every < 0 || eval_every > 100000000) {
    return absl::InvalidArgumentError(
        absl::StrCat("eval_every: must be in [0, 100000000], got ", eval_every));
  }
  if (eval_episodes < 1 || eval_episodes > 100000) {
    return absl::InvalidArgumentError(
        absl::StrCat("eval_episodes: must be in [1, 100000], got ", eval_episodes));
  }
  if (checkpoint_every < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("checkpoint_every: must be >= 0, got ", checkpoint_every));
  }
  if (keep_checkpoints < 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("keep_checkpoints: must be >= 1, got ", keep_checkpoints));
  }
  if (!(std::isfinite(max_wall_s) && max_wall_s >= 0 && max_wall_s <= 1e8)) {
    return absl::InvalidArgumentError(
        absl::StrCat("max_wall_s: must be finite and >= 0 (0: no limit), got ", max_wall_s, " s"));
  }
  if (seed > kMaxTrainingSeed) {
    return absl::InvalidArgumentError(
        absl::StrCat("seed: must be in [0, ", kMaxTrainingSeed, "], got ", seed));
  }
  if (!residual_base.empty() && !(residual_scale > 0 && residual_scale <= 1)) {
    return absl::InvalidArgumentError(
        absl::StrCat("residual_scale: must be in (0, 1], got ", residual_scale));
  }
  if (!(updates_per_step >= 0 && updates_per_step <= 64)) {
    return absl::InvalidArgumentError("updates_per_step: must be in [0, 64]");
  }
  if (replay_capacity < 1000) return absl::InvalidArgumentError("replay_capacity: must be >= 1000");
  if (out_dir.empty()) return absl::InvalidArgumentError("out: a run folder is required");
  if (absl::Status s = demos.Validate(); !s.ok()) return s;
  if (dagger.active() && jump_start.guide != nullptr) {
    return absl::InvalidArgumentError("dagger: not with a guide (the learner acts every step)");
  }
  if (dagger.active() && dagger.sac && !(demos.bc_weight > 0)) {
    return absl::InvalidArgumentError("bc_weight: DAgger with SAC needs a cloning weight > 0");
  }
  if (dagger.active() && !residual_base.empty()) {
    return absl::InvalidArgumentError("dagger: not with a residual (its labels are full actions)");
  }
  switch (LearnerOf(algorithm)) {
    case Learner::kSac:
      break;
    case Learner::kMaddpg:
      RETURN_IF_ERROR(maddpg.Validate());
      break;
    case Learner::kMappo:
      RETURN_IF_ERROR(mappo.Validate());
      break;
  }
  if (IsOnPolicy(algorithm)) {
    if (dagger.active() || jump_start.guide != nullptr || demos.active() ||
        !residual_base.empty()) {
      return absl::InvalidArgumentError(
          "algo: mappo learns from scratch (no --dagger, --guide, --demos or --residual)");
    }
  }
  if (curriculum != nullptr) RETURN_IF_ERROR(curriculum->Validate());
  return sac.Validate();
}

absl::Status ApplyTrainPreset(const std::string& name, TrainConfig* config, int* num_envs) {
  if (name == "paper") {
    config->episodes = 6000;
    config->warmup_steps = 1000;
    config->updates_per_step = 1.0;
    config->replay_capacity = 2048;
    config->sac.hidden = 256;
    config->sac.batch_size = 256;
    *num_envs = 1;
  } else if (name == "cpu-budget") {
    config->episodes = 1500;
    config->warmup_steps = 10000;
    config->updates_per_step = 0.5;
    config->replay_capacity = 300000;
    config->sac.hidden = 128;
    config->sac.batch_size = 256;
    if (config->max_wall_s == 0) config->max_wall_s = 75 * 60;
    *num_envs = 8;
  } else if (name == "bootstrap") {
    const double wall_limit = config->max_wall_s;  // the user's, if set
    RETURN_IF_ERROR(ApplyTrainPreset("cpu-budget", config, num_envs));
    config->max_wall_s = wall_limit > 0 ? wall_limit : 150 * 60;
    config->episodes = 1000;
    config->warmup_steps = 0;  // the cloned actor acts from the start
    config->sac.critic = CriticInput::kCentral;
    config->sac.critic_layer_norm = true;
    config->sac.target_entropy = -1.5;
    config->sac.entropy_backup = false;
    config->sac.initial_alpha = 0.01;
    config->demos.fraction = 0.5;
    config->demos.pretrain_actor_steps = 5000;
    config->demos.pretrain_critic_steps = 2000;
    config->demos.bc_weight = 5.0;
    config->demos.bc_anneal_episodes = 500;
  } else if (name == "bootstrap-dagger") {
    const double wall_limit = config->max_wall_s;
    RETURN_IF_ERROR(ApplyTrainPreset("bootstrap", config, num_envs));
    config->max_wall_s = wall_limit > 0 ? wall_limit : 45 * 60;
    config->episodes = 4000;
    config->sac.hidden = 256;
    config->demos.fraction = 0.25;
    config->demos.pretrain_critic_steps = 0;  // DAgger trains no critic
  } else if (name == "teacher") {
    RETURN_IF_ERROR(ApplyTrainPreset("cpu-budget", config, num_envs));
    config->max_wall_s = 45 * 60;
    config->episodes = 4000;
    config->sac.hidden = 256;
    config->demos.fraction = 0.25;
    config->demos.pretrain_actor_steps = 5000;
  } else if (name == "mappo") {
    config->mappo.env_steps = 20000000;
    config->mappo.rollout_steps = 128;
    if (config->max_wall_s == 0) config->max_wall_s = 120 * 60;
    *num_envs = 64;
  } else {
    return absl::InvalidArgumentError(
        absl::StrCat("preset: unknown \"", name,
                     "\" (cpu-budget, paper, bootstrap, bootstrap-dagger, teacher, mappo)"));
  }
  return absl::OkStatus();
}

sim::RewardPreset PresetReward(const std::string& name) {
  return name == "bootstrap" || name == "bootstrap-dagger" || name == "teacher" || name == "mappo"
             ? sim::RewardPreset::kTeam
             : sim::RewardPreset::kShaped;
}

std::vector<std::string> PresetParts(const std::string& name) {
  if (name != "bootstrap-dagger") return {};
  return {"dagger", "demos", "evader-velocity", "relative-bearing", "input-norm"};
}

absl::StatusOr<PresetRecipe> ApplyPresetRecipe(const std::string& name,
                                               const std::vector<std::string>& leave_out,
                                               sim::EpisodeConfig* episode) {
  if (name == "mappo") episode->team_potential = true;
  if (name == "teacher") {
    if (!leave_out.empty()) {
      return absl::InvalidArgumentError("leave-out: preset teacher has no parts to leave out");
    }
    PresetRecipe recipe;
    recipe.dagger_expert = "scripted-v2";
    recipe.demos = PresetRecipe::Demos::kRecorded;
    recipe.actor_input_norm = true;
    episode->evader_velocity = true;
    episode->relative_bearing = true;
    return recipe;
  }
  const std::vector<std::string> parts = PresetParts(name);
  std::vector<std::string> kept = parts;
  for (size_t i = 0; i < leave_out.size(); ++i) {
    const std::string& part = leave_out[i];
    if (parts.empty()) {
      return absl::InvalidArgumentError(
          absl::StrCat("leave-out: preset ", name, " has no parts to leave out"));
    }
    if (std::find(leave_out.begin(), leave_out.begin() + i, part) != leave_out.begin() + i) {
      return absl::InvalidArgumentError(absl::StrCat("leave-out: \"", part, "\" named twice"));
    }
    auto at = std::find(kept.begin(), kept.end(), part);
    if (at == kept.end()) {
      return absl::InvalidArgumentError(absl::StrCat("leave-out: ", name, " has no part \"", part,
                                                     "\" (", absl::StrJoin(parts, ", "), ")"));
    }
    kept.erase(at);
  }
  PresetRecipe recipe;
  if (parts.empty()) return recipe;
  auto has = [&](const char* part) {
    return std::find(kept.begin(), kept.end(), part) != kept.end();
  };
  if (has("dagger")) recipe.dagger_expert = "scripted-v2";
  recipe.demos = has("demos") ? PresetRecipe::Demos::kRequired : PresetRecipe::Demos::kRefused;
  recipe.actor_input_norm = has("input-norm") && has("demos");
  if (has("evader-velocity")) episode->evader_velocity = true;
  if (has("relative-bearing")) episode->relative_bearing = true;
  return recipe;
}

std::string PresetLabel(const std::string& name, const std::vector<std::string>& leave_out) {
  std::string label = name;
  for (const std::string& part : leave_out) absl::StrAppend(&label, " -", part);
  return label;
}

absl::StatusOr<std::string> AlgorithmPredictor(Algorithm algorithm, const std::string& requested) {
  if (algorithm == Algorithm::kS4ac) {
    if (requested != "hold" && requested != "ssig") {
      return absl::InvalidArgumentError("predictor: s4ac is SAC with the ssig predictor");
    }
    return std::string("ssig");
  }
  return requested;
}

void ApplyAlgorithmLearner(Algorithm algorithm, TrainConfig* config) {
  if (LearnerOf(algorithm) != Learner::kMaddpg) return;
  if (config->sac.critic == CriticInput::kPaper) config->sac.critic = CriticInput::kJoint;
}

void ApplyAlgorithm(Algorithm algorithm, sim::EpisodeConfig* episode) {
  if (algorithm != Algorithm::kSacOracle) return;
  episode->delay.latency = 0;
  episode->delay.update_period = 1;
  episode->delay.loss_probability = 0.0;
  episode->delay.extra_latency_max = 0;
}

}  // namespace auvhunt::learner

#include "runs/run_spec.h"

#include <algorithm>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "common/status_macros.h"
#include "geometry/sonar.h"
#include "learner/minibatch.h"
#include "learner/predictors.h"
#include "sim/scripted_policy.h"

namespace auvhunt::runs {
namespace {

// `status` with `prefix` in front of its message (OK stays OK).
absl::Status Under(const std::string& prefix, const absl::Status& status) {
  if (status.ok()) return status;
  return absl::Status(status.code(), absl::StrCat(prefix, status.message()));
}

absl::Status Refuse(const std::string& field, const std::string& why) {
  return absl::InvalidArgumentError(absl::StrCat(field, ": ", why));
}

// A scripted variant's name, or "" (none).
absl::Status CheckScripted(const std::string& field, const std::string& name) {
  if (name.empty() || sim::IsScriptedVariant(name)) return absl::OkStatus();
  return Refuse(field, absl::StrCat("unknown \"", name,
                                    "\" (a scripted variant: scripted-v2, scripted-v1, "
                                    "scripted-fit, ...; \"\" = none)"));
}

// The learner's own numbers, by TrainConfig's check of them (one place for
// their ranges); what it names is under "learner.".
absl::Status CheckLearnerNumbers(const LearnerSpec& l) {
  learner::TrainConfig tc;
  ApplyLearnerSpec(l, &tc);
  tc.out_dir = "-";  // not the spec's: the command's
  // The sections are checked on their own below, under their names.
  tc.sac = learner::SacConfig();
  tc.maddpg = learner::MaddpgConfig();
  tc.mappo = learner::MappoConfig();
  return Under("learner.", tc.Validate());
}

absl::Status CheckLearner(const LearnerSpec& l) {
  RETURN_IF_ERROR(CheckLearnerNumbers(l));
  switch (learner::LearnerOf(l.algorithm)) {
    case learner::Learner::kSac:
      return Under("learner.sac.", l.sac.Validate());
    case learner::Learner::kMaddpg:
      RETURN_IF_ERROR(Under("learner.sac.", l.sac.Validate()));
      return Under("learner.maddpg.", l.maddpg.Validate());
    case learner::Learner::kMappo:
      return Under("learner.mappo.", l.mappo.Validate());
  }
  return absl::OkStatus();
}

// What the stack's parts need of each other and of the learner.
absl::Status CheckStack(const StackSpec& s, learner::Algorithm algorithm) {
  const std::vector<std::string> predictors = learner::PredictorNames();
  if (std::find(predictors.begin(), predictors.end(), s.predictor) == predictors.end() &&
      s.predictor != "mlp" && s.predictor != "ssig") {
    return Refuse("stack.predictor",
                  absl::StrCat("unknown \"", s.predictor,
                               "\" (hold, dead_reckoning, kalman, oracle, mlp, ssig)"));
  }
  RETURN_IF_ERROR(CheckScripted("stack.residual_base", s.residual_base));
  RETURN_IF_ERROR(CheckScripted("stack.guide", s.guide));
  RETURN_IF_ERROR(CheckScripted("stack.dagger_expert", s.dagger_expert));
  RETURN_IF_ERROR(CheckScripted("stack.record_demos_with", s.record_demos_with));
  const bool has_demos = !s.demos.empty() || !s.record_demos_with.empty();
  if (!s.residual_base.empty() && !(s.residual_scale > 0 && s.residual_scale <= 1)) {
    return Refuse("stack.residual_scale",
                  absl::StrCat("must be in (0, 1], got ", s.residual_scale));
  }
  if (s.guide_steps < 0) {
    return Refuse("stack.guide_steps", absl::StrCat("must be >= 0, got ", s.guide_steps));
  }
  if (!s.dagger_expert.empty() && !s.guide.empty()) {
    return Refuse("stack.dagger_expert", "not with stack.guide (the learner acts every step)");
  }
  if (!s.dagger_expert.empty() && !s.residual_base.empty()) {
    return Refuse("stack.dagger_expert",
                  "not with stack.residual_base (its labels are full actions)");
  }
  if (has_demos && !s.residual_base.empty()) {
    return Refuse("stack.demos",
                  "not with stack.residual_base (a demo file holds no base actions)");
  }
  if (!s.record_demos_with.empty()) {
    if (!s.demos.empty()) {
      return Refuse("stack.record_demos_with", "not with stack.demos (one demo file or the other)");
    }
    if (s.record_demos_episodes < 1 || s.record_demos_episodes > 100000) {
      return Refuse("stack.record_demos_episodes",
                    absl::StrCat("must be in [1, 100000], got ", s.record_demos_episodes));
    }
  }
  if (s.actor_input_norm && !has_demos) {
    return Refuse("stack.actor_input_norm",
                  "needs stack.demos (the standardisation is the demos' moments)");
  }
  if (s.dagger_sac && s.dagger_expert.empty()) {
    return Refuse("stack.dagger_sac", "needs stack.dagger_expert");
  }
  if (s.dagger_sac && !(s.bc_weight > 0)) {
    return Refuse("stack.bc_weight", "DAgger with SAC needs a cloning weight > 0");
  }
  RETURN_IF_ERROR(Under("stack.", DemoSettingsOf(s).Validate()));
  const learner::Learner learner = learner::LearnerOf(algorithm);
  if (learner == learner::Learner::kMaddpg && !s.dagger_expert.empty() && !s.dagger_squared_error) {
    return Refuse("stack.dagger_squared_error",
                  "maddpg's deterministic actors imitate by squared error only");
  }
  if (learner == learner::Learner::kMappo && (!s.dagger_expert.empty() || !s.guide.empty() ||
                                              !s.demos.empty() || !s.residual_base.empty())) {
    return Refuse("learner.algorithm",
                  "mappo learns from scratch (no stack.dagger_expert, guide, demos or "
                  "residual_base)");
  }
  return absl::OkStatus();
}

}  // namespace

void ApplyLearnerSpec(const LearnerSpec& l, learner::TrainConfig* tc) {
  tc->algorithm = l.algorithm;
  tc->preset = l.preset;
  tc->seed = l.seed;
  tc->episodes = l.episodes;
  tc->warmup_steps = l.warmup_steps;
  tc->updates_per_step = l.updates_per_step;
  tc->replay_capacity = l.replay_capacity;
  tc->eval_every = l.eval_every;
  tc->eval_episodes = l.eval_episodes;
  tc->checkpoint_every = l.checkpoint_every;
  tc->keep_checkpoints = l.keep_checkpoints;
  tc->max_wall_s = l.max_wall_s;
  tc->sac = l.sac;
  tc->maddpg = l.maddpg;
  tc->mappo = l.mappo;
}

LearnerSpec LearnerSpecOf(const learner::TrainConfig& tc) {
  LearnerSpec l;
  l.algorithm = tc.algorithm;
  l.preset = tc.preset;
  l.seed = tc.seed;
  l.episodes = tc.episodes;
  l.warmup_steps = tc.warmup_steps;
  l.updates_per_step = tc.updates_per_step;
  l.replay_capacity = tc.replay_capacity;
  l.eval_every = tc.eval_every;
  l.eval_episodes = tc.eval_episodes;
  l.checkpoint_every = tc.checkpoint_every;
  l.keep_checkpoints = tc.keep_checkpoints;
  l.max_wall_s = tc.max_wall_s;
  l.sac = tc.sac;
  l.maddpg = tc.maddpg;
  l.mappo = tc.mappo;
  return l;
}

learner::DemoConfig DemoSettingsOf(const StackSpec& s) {
  learner::DemoConfig demos;
  demos.fraction = s.demo_fraction;
  demos.pretrain_actor_steps = s.pretrain_actor_steps;
  demos.pretrain_critic_steps = s.pretrain_critic_steps;
  demos.bc_weight = s.bc_weight;
  demos.bc_anneal_episodes = s.bc_anneal_episodes;
  return demos;
}

absl::Status RunSpec::Validate() const {
  if (scenario.empty()) return Refuse("scenario", "a scenario, layout file or set is required");
  geometry::SonarBackend parsed_backend;
  if (!geometry::ParseSonarBackend(backend, &parsed_backend)) {
    return Refuse("backend",
                  absl::StrCat("unknown \"", backend, "\" (auto, exact, octree, bullet)"));
  }
  if (num_envs < 1 || num_envs > 4096) {
    return Refuse("num_envs", absl::StrCat("must be in [1, 4096], got ", num_envs));
  }
  RETURN_IF_ERROR(Under("episode.", episode.Validate()));
  RETURN_IF_ERROR(CheckLearner(learner));
  RETURN_IF_ERROR(CheckStack(stack, learner.algorithm));
  if (curriculum) RETURN_IF_ERROR(Under("curriculum.", curriculum->Validate()));
  return absl::OkStatus();
}

}  // namespace auvhunt::runs

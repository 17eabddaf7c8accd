#include "clients/cli/learning_flags.h"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <memory>

#include "absl/strings/str_cat.h"
#include "common/status_macros.h"

namespace auvhunt::cli {
namespace {

bool Passed(const CLI::Option* o) { return o != nullptr && o->count() > 0; }

// "demo_fraction: must be …" as "--demo-fraction: must be …".
absl::Status AsFlag(const absl::Status& s) {
  std::string m(s.message());
  const size_t colon = std::min(m.find(':'), m.size());
  std::replace(m.begin(), m.begin() + colon, '_', '-');
  return absl::InvalidArgumentError(absl::StrCat("--", m));
}

}  // namespace

void LearningFlags::Register(CLI::App* t) {
  layer_norm_flag_ = t->add_flag("--critic-layer-norm", layer_norm_,
                                 "LayerNorm after each hidden layer of the critics");
  no_entropy_backup_flag_ = t->add_flag(
      "--no-entropy-backup", no_entropy_backup_,
      "drop alpha*log pi from the critics' target (the soft value's per-step entropy term)");
  target_entropy_flag_ =
      t->add_option("--target-entropy", target_entropy_,
                    "SAC's entropy target (default -3 = -|A|; -1.5 in the fixes of "
                    "docs/model.md#learning-from-the-scripted-hunters)");
  t->add_option("--demos", demos_,
                "demonstrations recorded by `auvhunt demos` (same env spec), mixed into every "
                "minibatch");
  demo_fraction_flag_ = t->add_option("--demo-fraction", demo_fraction_,
                                      "share of every minibatch from the demos, [0, 1]")
                            ->capture_default_str();
  pretrain_actor_flag_ = t->add_option("--pretrain-actor-steps", pretrain_actor_steps_,
                                       "behaviour-cloning steps on the demos before training");
  pretrain_critic_flag_ = t->add_option("--pretrain-critic-steps", pretrain_critic_steps_,
                                        "TD steps of the critics on the demos, after cloning");
  bc_weight_flag_ = t->add_option("--bc-weight", bc_weight_,
                                  "weight of the Q-filtered cloning term on demo rows (0 = off)");
  bc_anneal_flag_ = t->add_option("--bc-anneal-episodes", bc_anneal_episodes_,
                                  "the cloning weight falls linearly to 0 over these episodes "
                                  "(0 = constant)");
}

absl::Status LearningFlags::ApplySac(learner::TrainConfig* c, bool demos_recorded) const {
  if (Passed(layer_norm_flag_)) c->sac.critic_layer_norm = layer_norm_;
  if (Passed(no_entropy_backup_flag_)) c->sac.entropy_backup = !no_entropy_backup_;
  if (Passed(target_entropy_flag_)) c->sac.target_entropy = target_entropy_;
  learner::DemoConfig& d = c->demos;
  if (Passed(demo_fraction_flag_)) d.fraction = demo_fraction_;
  if (Passed(pretrain_actor_flag_)) d.pretrain_actor_steps = pretrain_actor_steps_;
  if (Passed(pretrain_critic_flag_)) d.pretrain_critic_steps = pretrain_critic_steps_;
  if (Passed(bc_weight_flag_)) d.bc_weight = bc_weight_;
  if (Passed(bc_anneal_flag_)) d.bc_anneal_episodes = bc_anneal_episodes_;
  if (absl::Status s = d.Validate(); !s.ok()) return AsFlag(s);
  // DAgger with SAC takes its cloning targets from the expert's labels.
  const bool bc_needs_demos = Passed(bc_weight_flag_) && !c->dagger.sac;
  if (demos_.empty() && !demos_recorded &&
      (Passed(pretrain_actor_flag_) || Passed(pretrain_critic_flag_) || bc_needs_demos)) {
    return absl::InvalidArgumentError(
        "--demos: --pretrain-actor-steps, --pretrain-critic-steps and --bc-weight need a demo "
        "file (--bc-weight also works with --dagger-learner sac)");
  }
  return absl::OkStatus();
}

std::string LearningFlags::EntropyFlagPassed() const {
  if (Passed(target_entropy_flag_)) return "--target-entropy";
  if (Passed(no_entropy_backup_flag_)) return "--no-entropy-backup";
  return "";
}

}  // namespace auvhunt::cli

#include "learner/maddpg_agent.h"

#include <torch/torch.h>

#include <algorithm>
#include <filesystem>
#include <utility>

#include "absl/strings/str_cat.h"
#include "common/status_macros.h"
#include "learner/team_networks.h"

namespace auvhunt::learner {

struct MaddpgAgent::Impl {
  Impl(int hunters, int obs_dim, const SacConfig& c, uint64_t seed, int central_dim)
      : h(hunters),
        d(obs_dim),
        c_dim(NeedsCentralState(c.critic) ? central_dim : 0),
        inputs(c.critic, hunters, obs_dim, central_dim),
        rng(at::make_generator<at::CPUGeneratorImpl>(seed)),
        actor(c.layout, hunters, obs_dim, c.hidden, 3, rng),
        critic(c.layout, hunters, inputs.size(), c.hidden, 1, rng, c.critic_layer_norm),
        actor_target(c.layout, hunters, obs_dim, c.hidden, 3, rng),
        critic_target(c.layout, hunters, inputs.size(), c.hidden, 1, rng, c.critic_layer_norm),
        actor_opt(actor->parameters(), torch::optim::AdamOptions(c.actor_lr)),
        critic_opt(critic->parameters(), torch::optim::AdamOptions(c.critic_lr)) {
    CopyParameters(actor, actor_target);
    CopyParameters(critic, critic_target);
    if (c.zero_actor_head) {
      ZeroHead(actor);
      ZeroHead(actor_target);
    }
  }

  // The actors' pre-tanh action [H, B, 3] for obs [H, B, D], standardised first.
  torch::Tensor ActorForward(TeamMlp& net, const torch::Tensor& obs) {
    return net->forward(input.Apply(obs));
  }

  // One squared-error step of tanh(μ(o)) towards `batch`'s actions; the
  // error per hunter and row.
  double CloningStep(const TransitionBatch& batch) {
    const int64_t b = batch.size;
    const auto obs = HunterMajor(batch.obs, b, h, d);
    const auto target = HunterMajor(batch.action, b, h, 3);
    const auto squared =
        (torch::tanh(ActorForward(actor, obs)) - target).pow(2).sum(2).mean(1).sum();
    actor_opt.zero_grad();
    squared.backward();
    actor_opt.step();
    return squared.item<double>() / h;
  }

  int h, d, c_dim;
  CriticInputs inputs;
  at::Generator rng;  // every random draw: initial weights, exploration noise
  TeamMlp actor, critic, actor_target, critic_target;
  torch::optim::Adam actor_opt, critic_opt;
  ActorInput input{d};  // the actors' input standardisation
  int64_t updates = 0;
  int64_t acted = 0;  // transitions acted in with exploration noise
};

MaddpgAgent::MaddpgAgent(int num_hunters, int obs_dim, const SacConfig& networks,
                         const MaddpgConfig& config, uint64_t seed, int central_dim)
    : networks_(networks),
      config_(config),
      impl_(std::make_unique<Impl>(num_hunters, obs_dim, networks, seed, central_dim)) {}

MaddpgAgent::~MaddpgAgent() = default;

double MaddpgAgent::exploration_noise() const {
  if (config_.noise_decay_transitions <= 0) return config_.noise_end;
  const double f = std::min(1.0, static_cast<double>(impl_->acted) /
                                     static_cast<double>(config_.noise_decay_transitions));
  return config_.noise_start + f * (config_.noise_end - config_.noise_start);
}

void MaddpgAgent::Act(const std::vector<float>& obs, int num_envs, bool deterministic,
                      std::vector<float>* actions) {
  torch::NoGradGuard no_grad;
  Impl& m = *impl_;
  auto a = torch::tanh(m.ActorForward(m.actor, HunterMajor(obs, num_envs, m.h, m.d)));
  if (!deterministic) {
    const double sigma = exploration_noise();
    a = (a + sigma * torch::randn(a.sizes(), m.rng, a.options())).clamp(-1.0, 1.0);
    m.acted += num_envs;
  }
  a = a.permute({1, 0, 2}).contiguous();
  actions->assign(a.data_ptr<float>(), a.data_ptr<float>() + a.numel());
}

UpdateStats MaddpgAgent::Update(const TransitionBatch& batch, const UpdateOptions& options) {
  Impl& m = *impl_;
  const int64_t b = batch.size, h = m.h, d = m.d;
  const auto obs = HunterMajor(batch.obs, b, h, d);
  const auto next_obs = HunterMajor(batch.next_obs, b, h, d);
  const auto act_bh = torch::from_blob(const_cast<float*>(batch.action.data()), {b, h, 3});
  const auto act = act_bh.permute({1, 0, 2}).contiguous();
  const auto reward =
      torch::from_blob(const_cast<float*>(batch.reward.data()), {b, h}).t().unsqueeze(2);
  const auto not_done = 1 - torch::from_blob(const_cast<float*>(batch.done.data()), {1, b, 1});
  torch::Tensor central, next_central;
  if (NeedsCentralState(networks_.critic)) {
    central = HunterMajor(batch.central, b, h, m.c_dim);
    next_central = HunterMajor(batch.next_central, b, h, m.c_dim);
  }

  // Critics: the target actors' joint next action.
  torch::Tensor target;
  {
    torch::NoGradGuard no_grad;
    const auto a2 = torch::tanh(m.ActorForward(m.actor_target, next_obs));
    const auto in2 = m.inputs.Of(next_obs, a2, a2.permute({1, 0, 2}), next_central);
    target = reward + networks_.gamma * not_done * m.critic_target->forward(in2);
  }
  const auto in = m.inputs.Of(obs, act, act_bh, central);
  const auto critic_loss = (m.critic->forward(in) - target).pow(2).mean({1, 2}).sum();
  m.critic_opt.zero_grad();
  critic_loss.backward();
  torch::nn::utils::clip_grad_norm_(m.critic->parameters(), config_.grad_clip);
  m.critic_opt.step();
  UpdateStats stats;
  stats.critic_loss = critic_loss.item<double>() / h;

  if (!options.critic_only) {
    // Actors: hunter i's own action from its actor, the others' from the buffer.
    const auto pre = m.ActorForward(m.actor, obs);
    const auto mu = torch::tanh(pre);
    const auto q_pi = m.critic->forward(m.inputs.Of(obs, mu, act_bh, central));
    auto actor_loss =
        (-q_pi).mean({1, 2}).sum() + config_.action_l2 * pre.pow(2).mean({1, 2}).sum();
    const bool labelled = static_cast<int64_t>(batch.label.size()) == b * h * 3;
    if (options.bc_weight > 0 && (labelled || static_cast<int64_t>(batch.demo.size()) == b)) {
      // Q-filtered cloning towards the label (DAgger) or the demo rows' action.
      const auto goal = labelled ? HunterMajor(batch.label, b, h, 3) : act;
      const auto mask = labelled
                            ? torch::ones({h, b, 1})
                            : torch::from_blob(const_cast<float*>(batch.demo.data()), {1, b, 1})
                                  .expand({h, b, 1});
      torch::Tensor filter;
      {
        torch::NoGradGuard no_grad;
        const auto q_goal = m.critic->forward(m.inputs.Of(obs, goal, act_bh, central));
        const auto q_mu = m.critic->forward(m.inputs.Of(obs, mu.detach(), act_bh, central));
        filter = (q_goal > q_mu).to(torch::kFloat32) * mask;
      }
      const double rows = std::max(1.0, mask.sum().item<double>() / h);
      const auto bc = (filter * (mu - goal).pow(2).sum(2, true)).sum({1, 2}) / rows;
      actor_loss = actor_loss + options.bc_weight * bc.sum();
      stats.bc_loss = bc.sum().item<double>() / h;
      stats.q_filter = filter.sum().item<double>() / std::max(1.0, mask.sum().item<double>());
    }
    m.actor_opt.zero_grad();
    actor_loss.backward();
    torch::nn::utils::clip_grad_norm_(m.actor->parameters(), config_.grad_clip);
    m.actor_opt.step();
    stats.actor_loss = actor_loss.item<double>() / h;
    PolyakUpdate(m.actor, m.actor_target, networks_.tau);
  }
  PolyakUpdate(m.critic, m.critic_target, networks_.tau);
  ++m.updates;
  stats.alpha = exploration_noise();
  return stats;
}

double MaddpgAgent::PretrainActor(const TransitionBatch& batch) {
  const double loss = impl_->CloningStep(batch);
  CopyParameters(impl_->actor, impl_->actor_target);  // online training starts from the clone
  return loss;
}

double MaddpgAgent::ImitationUpdate(const TransitionBatch& batch) {
  const double loss = impl_->CloningStep(batch);
  PolyakUpdate(impl_->actor, impl_->actor_target, networks_.tau);
  ++impl_->updates;
  return loss;
}

double MaddpgAgent::LikelihoodUpdate(const TransitionBatch& batch) {
  return ImitationUpdate(batch);
}

absl::Status MaddpgAgent::Save(const std::string& dir) const {
  try {
    Impl& m = *impl_;
    torch::save(m.actor, dir + "/actor.pt");
    torch::save(m.critic, dir + "/critic.pt");
    torch::save(m.actor_target, dir + "/actor_target.pt");
    torch::save(m.critic_target, dir + "/critic_target.pt");
    torch::save(m.actor_opt, dir + "/actor_opt.pt");
    torch::save(m.critic_opt, dir + "/critic_opt.pt");
    torch::save(m.rng.get_state(), dir + "/torch_rng.pt");
    torch::save(torch::tensor({m.updates, m.acted}), dir + "/maddpg_counters.pt");
    m.input.Save(dir + "/actor_input.pt");
  } catch (const std::exception& e) {
    return absl::InternalError(absl::StrCat(dir, ": saving the networks failed: ", e.what()));
  }
  return absl::OkStatus();
}

absl::Status MaddpgAgent::Load(const std::string& dir) {
  // torch::load resizes parameters to what the file holds: compare shapes.
  auto shapes = [this] {
    std::vector<std::vector<int64_t>> out;
    for (auto* net : {&impl_->actor, &impl_->critic}) {
      for (const auto& p : (*net)->parameters()) out.push_back(p.sizes().vec());
    }
    return out;
  };
  const auto before = shapes();
  auto status = LoadUnchecked(dir);
  if (status.ok() && shapes() != before) {
    return absl::InvalidArgumentError(absl::StrCat(
        dir,
        ": the saved networks have another shape (hidden size, hunters, observation or "
        "critic input)"));
  }
  return status;
}

absl::Status MaddpgAgent::LoadUnchecked(const std::string& dir) {
  if (!std::filesystem::exists(dir + "/maddpg_counters.pt")) {
    return absl::InvalidArgumentError(
        absl::StrCat(dir, ": not a MADDPG checkpoint (no maddpg_counters.pt)"));
  }
  try {
    Impl& m = *impl_;
    torch::load(m.actor, dir + "/actor.pt");
    torch::load(m.critic, dir + "/critic.pt");
    torch::load(m.actor_target, dir + "/actor_target.pt");
    torch::load(m.critic_target, dir + "/critic_target.pt");
    torch::load(m.actor_opt, dir + "/actor_opt.pt");
    torch::load(m.critic_opt, dir + "/critic_opt.pt");
    torch::Tensor rng;
    torch::load(rng, dir + "/torch_rng.pt");
    m.rng.set_state(rng);
    torch::Tensor counters;
    torch::load(counters, dir + "/maddpg_counters.pt");
    if (counters.numel() != 2) {
      return absl::InvalidArgumentError(absl::StrCat(dir, "/maddpg_counters.pt: not 2 counters"));
    }
    m.updates = counters[0].item<int64_t>();
    m.acted = counters[1].item<int64_t>();
    RETURN_IF_ERROR(m.input.Load(dir + "/actor_input.pt"));
  } catch (const std::exception& e) {
    return absl::InvalidArgumentError(
        absl::StrCat(dir, ": loading the networks failed (different sizes?): ", e.what()));
  }
  return absl::OkStatus();
}

void MaddpgAgent::SetActorInput(const std::vector<float>& mean, const std::vector<float>& scale) {
  impl_->input.Set(mean, scale);
}

absl::Status MaddpgAgent::ExportActors(const std::string& path) const {
  return WriteExportedActors(impl_->actor, impl_->input, path);
}

double MaddpgAgent::ParameterChecksum() const {
  torch::NoGradGuard no_grad;
  double sum = 0.0;
  for (auto* net : {&impl_->actor, &impl_->critic}) {
    for (const auto& p : (*net)->parameters()) sum += p.pow(2).sum().item<double>();
  }
  return sum;
}

int64_t MaddpgAgent::num_updates() const { return impl_->updates; }

}  // namespace auvhunt::learner

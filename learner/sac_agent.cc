#include "learner/sac_agent.h"

#include <torch/torch.h>

#include <cmath>
#include <filesystem>
#include <utility>

#include "absl/strings/str_cat.h"
#include "common/status_macros.h"
#include "learner/team_networks.h"

namespace auvhunt::learner {
namespace {

constexpr double kLogStdMin = -20.0, kLogStdMax = 2.0;

}  // namespace

struct SacAgent::Impl {
  Impl(int hunters, int obs_dim, const SacConfig& c, uint64_t seed, int central_dim)
      : h(hunters),
        d(obs_dim),
        c_dim(NeedsCentralState(c.critic) ? central_dim : 0),
        inputs(c.critic, hunters, obs_dim, central_dim),
        rng(at::make_generator<at::CPUGeneratorImpl>(seed)),
        actor(c.layout, hunters, obs_dim, c.hidden, 6, rng),
        q1(c.layout, hunters, inputs.size(), c.hidden, 1, rng, c.critic_layer_norm),
        q2(c.layout, hunters, inputs.size(), c.hidden, 1, rng, c.critic_layer_norm),
        q1_target(c.layout, hunters, inputs.size(), c.hidden, 1, rng, c.critic_layer_norm),
        q2_target(c.layout, hunters, inputs.size(), c.hidden, 1, rng, c.critic_layer_norm),
        log_alpha(torch::full({hunters, 1, 1}, std::log(c.initial_alpha)).set_requires_grad(true)),
        actor_opt(actor->parameters(), torch::optim::AdamOptions(c.actor_lr)),
        critic_opt(CriticParameters(), torch::optim::AdamOptions(c.critic_lr)),
        alpha_opt({log_alpha}, torch::optim::AdamOptions(c.alpha_lr)) {
    CopyParameters(q1, q1_target);
    CopyParameters(q2, q2_target);
    if (c.zero_actor_head) ZeroHead(actor);
  }

  std::vector<torch::Tensor> CriticParameters() {
    auto p = q1->parameters();
    auto p2 = q2->parameters();
    p.insert(p.end(), p2.begin(), p2.end());
    return p;
  }
  // log π of tanh(u) [H, B, 1] under the tanh-squashed Gaussian (mean,
  // log_std, std = exp(log_std)).
  static torch::Tensor TanhGaussianLogProb(const torch::Tensor& mean, const torch::Tensor& log_std,
                                           const torch::Tensor& std, const torch::Tensor& u) {
    const auto logp =
        (-0.5 * ((u - mean) / std).pow(2) - log_std - 0.5 * std::log(2 * M_PI)).sum(2, true);
    // log(1 − tanh²u) = 2(log 2 − u − softplus(−2u)), the stable form.
    return logp - (2.0 * (std::log(2.0) - u - torch::softplus(-2.0 * u))).sum(2, true);
  }

  // The actors' output [H, B, 6] for obs [H, B, D], standardised first.
  torch::Tensor ActorForward(const torch::Tensor& obs) { return actor->forward(input.Apply(obs)); }

  // Samples tanh-squashed actions and their log-probabilities for obs
  // [H, B, D]; `mean_out`, when given, receives the Gaussian's mean (before tanh).
  std::pair<torch::Tensor, torch::Tensor> Sample(const torch::Tensor& obs,
                                                 torch::Tensor* mean_out = nullptr) {
    const auto out = ActorForward(obs);
    const auto mean = out.slice(2, 0, 3);
    const auto log_std = out.slice(2, 3, 6).clamp(kLogStdMin, kLogStdMax);
    const auto std = log_std.exp();
    const auto u = mean + std * torch::randn(mean.sizes(), rng, mean.options());
    if (mean_out != nullptr) *mean_out = mean;
    return {torch::tanh(u), TanhGaussianLogProb(mean, log_std, std, u)};
  }

  // Log-probability [H, B, 1] of actions `a` [H, B, 3] in (−1, 1) under the
  // tanh-Gaussian of obs [H, B, D].
  torch::Tensor LogProb(const torch::Tensor& obs, const torch::Tensor& a) {
    const auto out = ActorForward(obs);
    const auto log_std = out.slice(2, 3, 6).clamp(kLogStdMin, kLogStdMax);
    return TanhGaussianLogProb(out.slice(2, 0, 3), log_std, log_std.exp(), torch::atanh(a));
  }

  // The actors' and temperatures' step of Update (after the critics').
  // `in_buffer` is the critics' input with the buffer's actions.
  void UpdateActor(const SacConfig& config, const TransitionBatch& batch, const torch::Tensor& obs,
                   const torch::Tensor& act, const torch::Tensor& act_bh,
                   const torch::Tensor& central, const torch::Tensor& in_buffer,
                   const UpdateOptions& options, UpdateStats* stats);

  int h, d, c_dim;
  CriticInputs inputs;
  at::Generator rng;  // every random draw: initial weights, sampled actions
  TeamMlp actor, q1, q2, q1_target, q2_target;
  torch::Tensor log_alpha;
  torch::optim::Adam actor_opt, critic_opt, alpha_opt;
  ActorInput input{d};  // the actors' input standardisation
  int64_t updates = 0;
};

SacAgent::SacAgent(int num_hunters, int obs_dim, const SacConfig& config, uint64_t seed,
                   int central_dim)
    : config_(config),
      impl_(std::make_unique<Impl>(num_hunters, obs_dim, config, seed, central_dim)) {}

SacAgent::~SacAgent() = default;

void SacAgent::Act(const std::vector<float>& obs, int num_envs, bool deterministic,
                   std::vector<float>* actions) {
  torch::NoGradGuard no_grad;
  const int h = impl_->h, d = impl_->d;
  auto x = torch::from_blob(const_cast<float*>(obs.data()), {num_envs, h, d}).permute({1, 0, 2});
  torch::Tensor a;
  if (deterministic) {
    a = torch::tanh(impl_->ActorForward(x.contiguous()).slice(2, 0, 3));
  } else {
    a = impl_->Sample(x.contiguous()).first;
  }
  a = a.permute({1, 0, 2}).contiguous();
  actions->assign(a.data_ptr<float>(), a.data_ptr<float>() + a.numel());
}

UpdateStats SacAgent::Update(const TransitionBatch& batch, const UpdateOptions& options) {
  Impl& m = *impl_;
  const int64_t b = batch.size, h = m.h, d = m.d;
  auto view = [](const std::vector<float>& v, std::vector<int64_t> shape) {
    return torch::from_blob(const_cast<float*>(v.data()), shape);
  };
  const auto obs = view(batch.obs, {b, h, d}).permute({1, 0, 2}).contiguous();
  const auto next_obs = view(batch.next_obs, {b, h, d}).permute({1, 0, 2}).contiguous();
  const auto act_bh = view(batch.action, {b, h, 3});
  const auto act = act_bh.permute({1, 0, 2}).contiguous();
  const auto reward = view(batch.reward, {b, h}).t().unsqueeze(2);
  const auto not_done = (1 - view(batch.done, {1, b, 1}));
  const double gamma = config_.gamma;
  torch::Tensor central, next_central;
  if (NeedsCentralState(config_.critic)) {
    central = view(batch.central, {b, h, m.c_dim}).permute({1, 0, 2}).contiguous();
    next_central = view(batch.next_central, {b, h, m.c_dim}).permute({1, 0, 2}).contiguous();
  }

  // Critics.
  torch::Tensor target;
  {
    torch::NoGradGuard no_grad;
    auto [a2, logp2] = m.Sample(next_obs);
    const auto in2 = m.inputs.Of(next_obs, a2, a2.permute({1, 0, 2}), next_central);
    auto soft = torch::min(m.q1_target->forward(in2), m.q2_target->forward(in2));
    if (config_.entropy_backup) soft = soft - m.log_alpha.exp() * logp2;
    target = reward + gamma * not_done * soft;
  }
  const auto in = m.inputs.Of(obs, act, act_bh, central);
  const auto critic_loss = ((m.q1->forward(in) - target).pow(2).mean({1, 2}) +
                            (m.q2->forward(in) - target).pow(2).mean({1, 2}))
                               .sum();
  m.critic_opt.zero_grad();
  critic_loss.backward();
  m.critic_opt.step();
  UpdateStats stats;
  stats.critic_loss = critic_loss.item<double>() / h;
  if (!options.critic_only)
    m.UpdateActor(config_, batch, obs, act, act_bh, central, in, options, &stats);

  // Targets.
  PolyakUpdate(m.q1, m.q1_target, config_.tau);
  PolyakUpdate(m.q2, m.q2_target, config_.tau);
  ++m.updates;
  stats.alpha = m.log_alpha.exp().mean().item<double>();
  return stats;
}

void SacAgent::Impl::UpdateActor(const SacConfig& config, const TransitionBatch& batch,
                                 const torch::Tensor& obs, const torch::Tensor& act,
                                 const torch::Tensor& act_bh, const torch::Tensor& central,
                                 const torch::Tensor& in_buffer, const UpdateOptions& options,
                                 UpdateStats* stats) {
  Impl& m = *this;
  const int64_t b = batch.size;
  // Actors: the critic sees the hunter's new action, the others' from the buffer.
  torch::Tensor mean;
  auto [a_new, logp] = m.Sample(obs, &mean);
  const auto in_pi = m.inputs.Of(obs, a_new, act_bh, central);
  const auto q_pi = torch::min(m.q1->forward(in_pi), m.q2->forward(in_pi));
  const auto alpha = m.log_alpha.exp().detach();
  auto actor_loss = (alpha * logp - q_pi).mean({1, 2}).sum();
  const bool labelled = static_cast<int64_t>(batch.label.size()) == b * h * 3;
  if (options.bc_weight > 0 && (labelled || static_cast<int64_t>(batch.demo.size()) == b)) {
    // Q-filtered cloning: pull μ(o) = tanh(mean) towards the target action
    // where the critic prefers it. The target is the expert's label on every
    // row when the batch has labels (DAgger), else the demonstrated action
    // on the demo rows.
    torch::Tensor target = act, mask;
    if (labelled) {
      target = torch::from_blob(const_cast<float*>(batch.label.data()), {b, h, 3})
                   .permute({1, 0, 2})
                   .contiguous();
      mask = torch::ones({h, b, 1});
    } else {
      mask = torch::from_blob(const_cast<float*>(batch.demo.data()), {1, b, 1}).expand({h, b, 1});
    }
    const auto mu = torch::tanh(mean);
    torch::Tensor filter;
    {
      torch::NoGradGuard no_grad;
      const auto in_mu = m.inputs.Of(obs, mu.detach(), act_bh, central);
      const auto in_target = labelled ? m.inputs.Of(obs, target, act_bh, central) : in_buffer;
      const auto q_target = torch::min(m.q1->forward(in_target), m.q2->forward(in_target));
      const auto q_mu = torch::min(m.q1->forward(in_mu), m.q2->forward(in_mu));
      filter = (q_target > q_mu).to(torch::kFloat32) * mask;
    }
    const double rows = std::max(1.0, mask.sum().item<double>() / h);
    const auto bc = (filter * (mu - target).pow(2).sum(2, true)).sum({1, 2}) / rows;
    actor_loss = actor_loss + options.bc_weight * bc.sum();
    stats->bc_loss = bc.sum().item<double>() / h;
    stats->q_filter = filter.sum().item<double>() / std::max(1.0, mask.sum().item<double>());
  }
  m.actor_opt.zero_grad();
  actor_loss.backward();
  m.actor_opt.step();

  // Temperatures.
  const auto alpha_loss =
      (-(m.log_alpha * (logp.detach() + config.target_entropy))).mean({1, 2}).sum();
  m.alpha_opt.zero_grad();
  alpha_loss.backward();
  m.alpha_opt.step();
  stats->actor_loss = actor_loss.item<double>() / h;
  stats->alpha_loss = alpha_loss.item<double>() / h;
  stats->entropy = -logp.mean().item<double>();
}

namespace {

// `batch`'s observations [H, B, D] and actions [H, B, 3] for the actors'
// cloning steps. Demonstrated actions are clipped to ±(1 − 1e-3) when
// recorded; the clamp keeps atanh finite for any other source.
std::pair<torch::Tensor, torch::Tensor> CloningTensors(const TransitionBatch& batch, int64_t h,
                                                       int64_t d) {
  const int64_t b = batch.size;
  auto obs = torch::from_blob(const_cast<float*>(batch.obs.data()), {b, h, d})
                 .permute({1, 0, 2})
                 .contiguous();
  auto act = torch::from_blob(const_cast<float*>(batch.action.data()), {b, h, 3})
                 .permute({1, 0, 2})
                 .clamp(-1 + 1e-6, 1 - 1e-6)
                 .contiguous();
  return {obs, act};
}

}  // namespace

double SacAgent::PretrainActor(const TransitionBatch& batch) {
  Impl& m = *impl_;
  const int64_t h = m.h;
  const auto [obs, act] = CloningTensors(batch, h, m.d);
  const auto loss = -m.LogProb(obs, act).mean({1, 2}).sum();
  m.actor_opt.zero_grad();
  loss.backward();
  m.actor_opt.step();
  return loss.item<double>() / h;
}

double SacAgent::LikelihoodUpdate(const TransitionBatch& batch) {
  const double nll = PretrainActor(batch);
  ++impl_->updates;
  return nll;
}

double SacAgent::ImitationUpdate(const TransitionBatch& batch) {
  Impl& m = *impl_;
  const int64_t h = m.h;
  const auto [obs, label] = CloningTensors(batch, h, m.d);
  const auto out = m.ActorForward(obs);
  const auto mean = out.slice(2, 0, 3);
  const auto log_std = out.slice(2, 3, 6).clamp(kLogStdMin, kLogStdMax);
  // The deterministic action tanh(mean) by squared error (the scripted labels
  // are mostly saturated, where a likelihood would chase atanh(±0.999)); the
  // spread by the likelihood of the labels around that mean, held fixed.
  const auto squared = (torch::tanh(mean) - label).pow(2).sum(2).mean(1);
  const auto nll =
      -Impl::TanhGaussianLogProb(mean.detach(), log_std, log_std.exp(), torch::atanh(label))
           .mean({1, 2});
  const auto loss = (squared + nll).sum();
  m.actor_opt.zero_grad();
  loss.backward();
  m.actor_opt.step();
  ++m.updates;
  return squared.sum().item<double>() / h;
}

absl::Status SacAgent::Save(const std::string& dir) const {
  try {
    Impl& m = *impl_;
    torch::save(m.actor, dir + "/actor.pt");
    torch::save(m.q1, dir + "/q1.pt");
    torch::save(m.q2, dir + "/q2.pt");
    torch::save(m.q1_target, dir + "/q1_target.pt");
    torch::save(m.q2_target, dir + "/q2_target.pt");
    torch::save(m.log_alpha, dir + "/log_alpha.pt");
    torch::save(m.actor_opt, dir + "/actor_opt.pt");
    torch::save(m.critic_opt, dir + "/critic_opt.pt");
    torch::save(m.alpha_opt, dir + "/alpha_opt.pt");
    torch::save(m.rng.get_state(), dir + "/torch_rng.pt");
    torch::save(torch::tensor({m.updates}), dir + "/updates.pt");
    m.input.Save(dir + "/actor_input.pt");
  } catch (const std::exception& e) {
    return absl::InternalError(absl::StrCat(dir, ": saving the networks failed: ", e.what()));
  }
  return absl::OkStatus();
}

absl::Status SacAgent::Load(const std::string& dir) {
  // torch::load resizes parameters to what the file holds: compare shapes.
  auto shapes = [this] {
    std::vector<std::vector<int64_t>> out;
    for (auto* net : {&impl_->actor, &impl_->q1, &impl_->q2}) {
      for (const auto& p : (*net)->parameters()) out.push_back(p.sizes().vec());
    }
    return out;
  };
  const auto before = shapes();
  auto status = LoadUnchecked(dir);
  if (status.ok() && shapes() != before) {
    return absl::InvalidArgumentError(absl::StrCat(
        dir, ": the saved networks have another shape (hidden size, hunters or observation)"));
  }
  return status;
}

absl::Status SacAgent::LoadUnchecked(const std::string& dir) {
  try {
    Impl& m = *impl_;
    torch::load(m.actor, dir + "/actor.pt");
    torch::load(m.q1, dir + "/q1.pt");
    torch::load(m.q2, dir + "/q2.pt");
    torch::load(m.q1_target, dir + "/q1_target.pt");
    torch::load(m.q2_target, dir + "/q2_target.pt");
    torch::Tensor log_alpha;
    torch::load(log_alpha, dir + "/log_alpha.pt");
    {
      torch::NoGradGuard no_grad;
      m.log_alpha.copy_(log_alpha);
    }
    torch::load(m.actor_opt, dir + "/actor_opt.pt");
    torch::load(m.critic_opt, dir + "/critic_opt.pt");
    torch::load(m.alpha_opt, dir + "/alpha_opt.pt");
    torch::Tensor rng;
    torch::load(rng, dir + "/torch_rng.pt");
    m.rng.set_state(rng);
    torch::Tensor updates;
    torch::load(updates, dir + "/updates.pt");
    m.updates = updates.item<int64_t>();
    if (std::filesystem::exists(dir + "/actor_input.pt")) {  // absent before standardisation
      RETURN_IF_ERROR(m.input.Load(dir + "/actor_input.pt"));
    }
  } catch (const std::exception& e) {
    return absl::InvalidArgumentError(
        absl::StrCat(dir, ": loading the networks failed (different sizes?): ", e.what()));
  }
  return absl::OkStatus();
}

absl::Status SacAgent::ExportActors(const std::string& path) const {
  return WriteExportedActors(impl_->actor, impl_->input, path);
}

double SacAgent::ParameterChecksum() const {
  torch::NoGradGuard no_grad;
  double sum = 0.0;
  for (auto* net : {&impl_->actor, &impl_->q1, &impl_->q2}) {
    for (const auto& p : (*net)->parameters()) sum += p.pow(2).sum().item<double>();
  }
  return sum + impl_->log_alpha.sum().item<double>();
}

int64_t SacAgent::num_updates() const { return impl_->updates; }

void SacAgent::SetActorInput(const std::vector<float>& mean, const std::vector<float>& scale) {
  impl_->input.Set(mean, scale);
}

}  // namespace auvhunt::learner

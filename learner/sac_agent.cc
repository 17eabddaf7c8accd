#include "learner/sac_agent.h"

#include <torch/torch.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <utility>

#include "absl/strings/str_cat.h"
#include "common/check.h"

namespace auvhunt::learner {
namespace {

// Linear layers of E members applied at once: x [E, B, in] → [E, B, out].
// Initialised uniform in ±1/√in from `rng`.
struct EnsembleLinearImpl : torch::nn::Module {
  EnsembleLinearImpl(int members, int in, int out, at::Generator rng) {
    const double bound = 1.0 / std::sqrt(static_cast<double>(in));
    weight =
        register_parameter("weight", torch::empty({members, in, out}).uniform_(-bound, bound, rng));
    bias = register_parameter("bias", torch::empty({members, 1, out}).uniform_(-bound, bound, rng));
  }
  torch::Tensor forward(const torch::Tensor& x) { return torch::baddbmm(bias, x, weight); }
  torch::Tensor weight, bias;
};
TORCH_MODULE(EnsembleLinear);

// Two hidden ReLU layers and a linear head, for E members; optionally a
// LayerNorm (per-member gain and bias) after each hidden layer.
struct EnsembleMlpImpl : torch::nn::Module {
  EnsembleMlpImpl(int members, int in, int hidden, int out, at::Generator rng,
                  bool layer_norm = false)
      : l1(register_module("l1", EnsembleLinear(members, in, hidden, rng))),
        l2(register_module("l2", EnsembleLinear(members, hidden, hidden, rng))),
        l3(register_module("l3", EnsembleLinear(members, hidden, out, rng))),
        layer_norm(layer_norm) {
    if (layer_norm) {
      for (int k = 0; k < 2; ++k) {
        gain[k] = register_parameter(absl::StrCat("ln", k + 1, "_gain"),
                                     torch::ones({members, 1, hidden}));
        shift[k] = register_parameter(absl::StrCat("ln", k + 1, "_bias"),
                                      torch::zeros({members, 1, hidden}));
      }
    }
  }
  torch::Tensor Normalize(const torch::Tensor& x, int k) {
    if (!layer_norm) return x;
    // The fused kernel normalises; the per-member gain and bias follow.
    return torch::addcmul(shift[k], torch::layer_norm(x, {x.size(-1)}), gain[k]);
  }
  torch::Tensor forward(torch::Tensor x) {
    x = torch::relu(Normalize(l1->forward(x), 0));
    x = torch::relu(Normalize(l2->forward(x), 1));
    return l3->forward(x);
  }
  EnsembleLinear l1, l2, l3;
  bool layer_norm;
  torch::Tensor gain[2], shift[2];
};
TORCH_MODULE(EnsembleMlp);

// Per-hunter networks under a NetworkLayout: x [H, B, in] → [H, B, out].
struct TeamMlpImpl : torch::nn::Module {
  TeamMlpImpl(NetworkLayout layout, int hunters, int in, int hidden, int out, at::Generator rng,
              bool layer_norm = false)
      : layout(layout), hunters(hunters) {
    if (layout == NetworkLayout::kLoop) {
      for (int i = 0; i < hunters; ++i) {
        loop.push_back(register_module(absl::StrCat("h", i),
                                       EnsembleMlp(1, in, hidden, out, rng, layer_norm)));
      }
    } else {
      net = register_module("net", EnsembleMlp(layout == NetworkLayout::kShared ? 1 : hunters, in,
                                               hidden, out, rng, layer_norm));
    }
  }
  torch::Tensor forward(const torch::Tensor& x) {
    switch (layout) {
      case NetworkLayout::kEnsemble:
        return net->forward(x);
      case NetworkLayout::kShared: {
        const auto h = x.size(0), b = x.size(1);
        return net->forward(x.reshape({1, h * b, x.size(2)})).reshape({h, b, -1});
      }
      case NetworkLayout::kLoop: {
        std::vector<torch::Tensor> outs;
        for (int i = 0; i < hunters; ++i) outs.push_back(loop[i]->forward(x.slice(0, i, i + 1)));
        return torch::cat(outs, 0);
      }
    }
    return x;
  }
  NetworkLayout layout;
  int hunters;
  EnsembleMlp net{nullptr};
  std::vector<EnsembleMlp> loop;
};
TORCH_MODULE(TeamMlp);

constexpr double kLogStdMin = -20.0, kLogStdMax = 2.0;

}  // namespace

struct SacAgent::Impl {
  Impl(int hunters, int obs_dim, const SacConfig& c, uint64_t seed, int central_dim)
      : h(hunters),
        d(obs_dim),
        c_dim(c.critic == CriticInput::kCentral ? central_dim : 0),
        critic_in(c_dim + obs_dim + (c.critic == CriticInput::kIndependent ? 3 : 3 * hunters)),
        rng(at::make_generator<at::CPUGeneratorImpl>(seed)),
        actor(c.layout, hunters, obs_dim, c.hidden, 6, rng),
        q1(c.layout, hunters, critic_in, c.hidden, 1, rng, c.critic_layer_norm),
        q2(c.layout, hunters, critic_in, c.hidden, 1, rng, c.critic_layer_norm),
        q1_target(c.layout, hunters, critic_in, c.hidden, 1, rng, c.critic_layer_norm),
        q2_target(c.layout, hunters, critic_in, c.hidden, 1, rng, c.critic_layer_norm),
        log_alpha(torch::full({hunters, 1, 1}, std::log(c.initial_alpha)).set_requires_grad(true)),
        actor_opt(actor->parameters(), torch::optim::AdamOptions(c.actor_lr)),
        critic_opt(CriticParameters(), torch::optim::AdamOptions(c.critic_lr)),
        alpha_opt({log_alpha}, torch::optim::AdamOptions(c.alpha_lr)) {
    torch::NoGradGuard no_grad;
    CopyInto(q1, q1_target);
    CopyInto(q2, q2_target);
    if (c.zero_actor_head) {
      std::vector<EnsembleMlp> nets =
          c.layout == NetworkLayout::kLoop ? actor->loop : std::vector<EnsembleMlp>{actor->net};
      for (auto& net : nets) {
        net->l3->weight.zero_();
        net->l3->bias.zero_();
      }
    }
    // Cyclic action order: joint action of hunter i lists i, i+1, … (mod H).
    std::vector<int64_t> idx;
    for (int i = 0; i < h; ++i)
      for (int k = 0; k < h; ++k) idx.push_back((i + k) % h);
    cyclic = torch::tensor(idx).reshape({h, 1, h, 1});
    input_shift = torch::zeros({1, 1, obs_dim});
    input_scale = torch::ones({1, 1, obs_dim});
  }

  std::vector<torch::Tensor> CriticParameters() {
    auto p = q1->parameters();
    auto p2 = q2->parameters();
    p.insert(p.end(), p2.begin(), p2.end());
    return p;
  }
  static void CopyInto(TeamMlp& from, TeamMlp& to) {
    auto src = from->parameters();
    auto dst = to->parameters();
    for (size_t i = 0; i < src.size(); ++i) dst[i].copy_(src[i]);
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
  torch::Tensor ActorForward(const torch::Tensor& obs) {
    return actor->forward((obs - input_shift) * input_scale);
  }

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

  // Critic input for obs [H, B, D] and either the hunters' own actions
  // [H, B, 3] (own) with the others from `others` [B, H, 3]; `central` is
  // [H, B, C] for CriticInput::kCentral (undefined otherwise).
  torch::Tensor CriticInputOf(const torch::Tensor& obs, const torch::Tensor& own,
                              const torch::Tensor& others, CriticInput kind,
                              const torch::Tensor& central = {}) {
    if (kind == CriticInput::kIndependent) return torch::cat({obs, own}, 2);
    const auto b = obs.size(1);
    // joint[i, :, j, :] = own[i] where j == i, else others[:, j].
    auto base = others.unsqueeze(0).expand({h, b, h, 3});
    auto eye = torch::eye(h).reshape({h, 1, h, 1});
    auto joint = base * (1 - eye) + own.unsqueeze(2) * eye;
    joint = joint.gather(2, cyclic.expand({h, b, h, 3}));
    if (kind == CriticInput::kCentral) {
      return torch::cat({central, obs, joint.reshape({h, b, 3 * h})}, 2);
    }
    return torch::cat({obs, joint.reshape({h, b, 3 * h})}, 2);
  }

  // The actors' and temperatures' step of Update (after the critics').
  // `in_buffer` is the critics' input with the buffer's actions.
  void UpdateActor(const SacConfig& config, const TransitionBatch& batch, const torch::Tensor& obs,
                   const torch::Tensor& act, const torch::Tensor& act_bh,
                   const torch::Tensor& central, const torch::Tensor& in_buffer,
                   const UpdateOptions& options, UpdateStats* stats);

  int h, d, c_dim, critic_in;
  at::Generator rng;  // every random draw: initial weights, sampled actions
  TeamMlp actor, q1, q2, q1_target, q2_target;
  torch::Tensor log_alpha;
  torch::optim::Adam actor_opt, critic_opt, alpha_opt;
  torch::Tensor cyclic;
  // The actors' input standardisation, [1, 1, D]: (x − shift) · scale.
  torch::Tensor input_shift, input_scale;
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
  if (config_.critic == CriticInput::kCentral) {
    central = view(batch.central, {b, h, m.c_dim}).permute({1, 0, 2}).contiguous();
    next_central = view(batch.next_central, {b, h, m.c_dim}).permute({1, 0, 2}).contiguous();
  }

  // Critics.
  torch::Tensor target;
  {
    torch::NoGradGuard no_grad;
    auto [a2, logp2] = m.Sample(next_obs);
    const auto in2 =
        m.CriticInputOf(next_obs, a2, a2.permute({1, 0, 2}), config_.critic, next_central);
    auto soft = torch::min(m.q1_target->forward(in2), m.q2_target->forward(in2));
    if (config_.entropy_backup) soft = soft - m.log_alpha.exp() * logp2;
    target = reward + gamma * not_done * soft;
  }
  const auto in = m.CriticInputOf(obs, act, act_bh, config_.critic, central);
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
  {
    torch::NoGradGuard no_grad;
    const double tau = config_.tau;
    for (auto [net, tgt] : {std::pair{&m.q1, &m.q1_target}, std::pair{&m.q2, &m.q2_target}}) {
      auto src = (*net)->parameters();
      auto dst = (*tgt)->parameters();
      for (size_t i = 0; i < src.size(); ++i) dst[i].mul_(1 - tau).add_(src[i], tau);
    }
  }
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
  const auto in_pi = m.CriticInputOf(obs, a_new, act_bh, config.critic, central);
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
      const auto in_mu = m.CriticInputOf(obs, mu.detach(), act_bh, config.critic, central);
      const auto in_target =
          labelled ? m.CriticInputOf(obs, target, act_bh, config.critic, central) : in_buffer;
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
    torch::save(torch::cat({m.input_shift, m.input_scale}, 0), dir + "/actor_input.pt");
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
      torch::Tensor input;
      torch::load(input, dir + "/actor_input.pt");
      if (input.sizes() != torch::IntArrayRef({2, 1, m.d})) {
        return absl::InvalidArgumentError(
            absl::StrCat(dir, "/actor_input.pt: not the actors' input size"));
      }
      m.input_shift = input.slice(0, 0, 1).clone();
      m.input_scale = input.slice(0, 1, 2).clone();
    }
  } catch (const std::exception& e) {
    return absl::InvalidArgumentError(
        absl::StrCat(dir, ": loading the networks failed (different sizes?): ", e.what()));
  }
  return absl::OkStatus();
}

absl::Status SacAgent::ExportActors(const std::string& path) const {
  // Layout: for each layer l1, l2, l3: weight [E][in][out] then bias [E][out],
  // float32 little-endian; E = hunters (ensemble, loop) or 1 (shared).
  std::ofstream out(path, std::ios::binary);
  if (!out) return absl::InternalError(absl::StrCat(path, ": cannot write"));
  torch::NoGradGuard no_grad;
  Impl& m = *impl_;
  auto write = [&](const torch::Tensor& t) {
    const auto c = t.contiguous().to(torch::kFloat32);
    out.write(reinterpret_cast<const char*>(c.data_ptr<float>()),
              static_cast<std::streamsize>(c.numel() * sizeof(float)));
  };
  std::vector<EnsembleMlp> nets;
  if (config_.layout == NetworkLayout::kLoop) {
    nets = m.actor->loop;
  } else {
    nets = {m.actor->net};
  }
  for (const char* layer : {"l1", "l2", "l3"}) {
    std::vector<torch::Tensor> w, bias;
    for (auto& net : nets) {
      auto* lin = net->named_children()[layer]->as<EnsembleLinearImpl>();
      if (std::string(layer) == "l1") {
        // The standardisation folded in: W' = diag(scale)·W, b' = b − shift·W'.
        const auto scaled = lin->weight * m.input_scale.reshape({1, m.d, 1});
        w.push_back(scaled);
        bias.push_back(lin->bias - torch::matmul(m.input_shift.reshape({1, 1, m.d}), scaled));
        continue;
      }
      w.push_back(lin->weight);
      bias.push_back(lin->bias);
    }
    write(torch::cat(w, 0));
    write(torch::cat(bias, 0).squeeze(1));
  }
  if (!out) return absl::InternalError(absl::StrCat(path, ": write failed"));
  return absl::OkStatus();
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
  AUVHUNT_CHECK(static_cast<int>(mean.size()) == impl_->d &&
                static_cast<int>(scale.size()) == impl_->d);
  impl_->input_shift = torch::tensor(mean).reshape({1, 1, impl_->d});
  impl_->input_scale = torch::tensor(scale).reshape({1, 1, impl_->d});
}

}  // namespace auvhunt::learner

#include "learner/mappo_agent.h"

#include <torch/torch.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <utility>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "common/status_macros.h"
#include "learner/collective_torch.h"
#include "learner/ppo_math.h"
#include "learner/team_networks.h"

namespace auvhunt::learner {
namespace {

// Orthogonal weights (Saxe et al.) for every member of `layer`, scaled by
// `gain`, drawn from `rng`; biases zero.
void OrthogonalInit(const EnsembleLinear& layer, double gain, at::Generator rng) {
  torch::NoGradGuard no_grad;
  const int64_t members = layer->weight.size(0), in = layer->weight.size(1),
                out = layer->weight.size(2);
  for (int64_t e = 0; e < members; ++e) {
    const auto a = torch::randn({std::max(in, out), std::min(in, out)}, rng);
    auto [q, r] = at::linalg_qr(a);
    q = q * torch::sign(torch::diagonal(r)).unsqueeze(0);
    layer->weight[e].copy_((in >= out ? q : q.t()) * gain);
  }
  layer->bias.zero_();
}

void OrthogonalInit(const EnsembleMlp& net, double last_gain, at::Generator rng) {
  OrthogonalInit(net->l1, std::sqrt(2.0), rng);
  OrthogonalInit(net->l2, std::sqrt(2.0), rng);
  OrthogonalInit(net->l3, last_gain, rng);
}

torch::Tensor Rows(const std::vector<float>& v, int64_t rows, int64_t cols) {
  return torch::from_blob(const_cast<float*>(v.data()), {rows, cols}).clone();
}

// The mean and deviation of `adv` over every rank's rows (`count` each).
absl::StatusOr<std::array<double, 2>> UnionMoments(Collective* collective,
                                                   const torch::Tensor& adv) {
  const auto a = adv.to(torch::kFloat64);
  std::vector<double> sums{a.sum().item<double>(), a.pow(2).sum().item<double>(),
                           static_cast<double>(a.numel())};
  RETURN_IF_ERROR(collective->AllReduceSum(&sums));
  const double mean = sums[0] / sums[2];
  return std::array<double, 2>{mean, std::sqrt(std::max(0.0, sums[1] / sums[2] - mean * mean))};
}

// The Gaussian's log σ is kept in [kMinLogStd, kMaxLogStd]: past σ ≈ 1.6 the
// tanh saturates and a wider Gaussian only adds noise, which its entropy
// bonus would otherwise reward without bound (measured: RESULTS.md).
constexpr double kMinLogStd = -5.0, kMaxLogStd = 0.5;

}  // namespace

struct MappoAgent::Impl {
  Impl(int hunters, int obs_dim, int value_dim, const MappoConfig& c, uint64_t seed)
      : h(hunters),
        d(obs_dim),
        v_dim(value_dim),
        rng(at::make_generator<at::CPUGeneratorImpl>(seed)),
        actor(NetworkLayout::kShared, hunters, obs_dim, c.hidden, 6, rng),
        value(1, value_dim, c.hidden, 1, rng, /*layer_norm=*/true),
        log_std(torch::full({3}, c.initial_log_std).set_requires_grad(true)),
        opt(Parameters(), torch::optim::AdamOptions(c.lr).eps(c.adam_eps)) {
    OrthogonalInit(actor->net, 0.01, rng);
    OrthogonalInit(value, 1.0, rng);
  }

  std::vector<torch::Tensor> Parameters() {
    auto p = actor->parameters();
    for (const auto& v : value->parameters()) p.push_back(v);
    p.push_back(log_std);
    return p;
  }
  // The Gaussian's mean [1, R, 3] for observation rows [R, D].
  torch::Tensor Mean(const torch::Tensor& obs) {
    return actor->forward(input.Apply(obs.unsqueeze(0))).slice(2, 0, 3);
  }
  // The Gaussian's log σ [3], within its bounds.
  torch::Tensor LogStd() const { return log_std.clamp(kMinLogStd, kMaxLogStd); }
  // log N(u; mean, σ) summed over the three numbers: [1, R].
  torch::Tensor LogProb(const torch::Tensor& mean, const torch::Tensor& u) const {
    const auto ls = LogStd();
    return (-0.5 * ((u - mean) / ls.exp()).pow(2) - ls - 0.5 * std::log(2 * M_PI)).sum(2);
  }
  torch::Tensor Entropy() const { return (0.5 + 0.5 * std::log(2 * M_PI) + LogStd()).sum(); }
  // Normalised V [R] for value input rows [R, V].
  torch::Tensor Value(const torch::Tensor& value_in) {
    return value->forward(value_in.unsqueeze(0)).reshape({-1});
  }

  struct Tensors {
    torch::Tensor obs, value_in, u, old_logp, adv, target;
  };
  // The loss of one minibatch and its statistics. Its advantages are
  // normalised by their own mean and deviation, or by `adv_moments` (mean,
  // deviation) when given (those of the union of the ranks' minibatches).
  torch::Tensor Loss(const MappoConfig& c, const Tensors& t, PpoStats* stats,
                     const double* adv_moments = nullptr) {
    const auto mean = Mean(t.obs);
    const auto logp = LogProb(mean, t.u.unsqueeze(0)).reshape({-1});
    const auto log_ratio = logp - t.old_logp;
    const auto ratio = log_ratio.exp();
    const auto adv = adv_moments != nullptr
                         ? (t.adv - adv_moments[0]) / (adv_moments[1] + 1e-8)
                         : (t.adv - t.adv.mean()) / (t.adv.std(/*unbiased=*/false) + 1e-8);
    const auto surrogate =
        -torch::min(ratio * adv, torch::clamp(ratio, 1 - c.clip, 1 + c.clip) * adv).mean();
    const auto entropy = Entropy();
    const auto v = Value(t.value_in);
    const auto value_loss = torch::huber_loss(v, t.target, at::Reduction::Mean, c.huber_delta);
    {
      torch::NoGradGuard no_grad;
      stats->policy_loss += surrogate.item<double>();
      stats->value_loss += value_loss.item<double>();
      stats->entropy += entropy.item<double>();
      stats->approx_kl += ((ratio - 1) - log_ratio).mean().item<double>();
      stats->clip_fraction += ((ratio - 1).abs() > c.clip).to(torch::kFloat).mean().item<double>();
    }
    return surrogate - c.entropy_coef * entropy + c.value_coef * value_loss;
  }

  int h, d, v_dim;
  at::Generator rng;
  TeamMlp actor;
  EnsembleMlp value;
  torch::Tensor log_std;
  torch::optim::Adam opt;
  ActorInput input{d};
  ValueNorm value_norm;
  int64_t updates = 0;
};

MappoAgent::MappoAgent(int num_hunters, int obs_dim, int value_dim, const MappoConfig& config,
                       uint64_t seed)
    : config_(config),
      impl_(std::make_unique<Impl>(num_hunters, obs_dim, value_dim, config, seed)) {}

MappoAgent::~MappoAgent() = default;

void MappoAgent::Act(const std::vector<float>& obs, int num_envs, bool deterministic,
                     std::vector<float>* actions) {
  if (!deterministic) {
    std::vector<float> u, logp;
    Sample(obs, num_envs, &u, &logp, actions);
    return;
  }
  torch::NoGradGuard no_grad;
  const int64_t rows = static_cast<int64_t>(num_envs) * impl_->h;
  const auto a = torch::tanh(impl_->Mean(Rows(obs, rows, impl_->d))).contiguous();
  actions->assign(a.data_ptr<float>(), a.data_ptr<float>() + a.numel());
}

void MappoAgent::Sample(const std::vector<float>& obs, int num_envs, std::vector<float>* u,
                        std::vector<float>* log_prob, std::vector<float>* actions) {
  torch::NoGradGuard no_grad;
  Impl& m = *impl_;
  const int64_t rows = static_cast<int64_t>(num_envs) * m.h;
  const auto mean = m.Mean(Rows(obs, rows, m.d));
  const auto sample =
      (mean + m.LogStd().exp() * torch::randn(mean.sizes(), m.rng, mean.options())).contiguous();
  const auto logp = m.LogProb(mean, sample).contiguous();
  const auto a = torch::tanh(sample).contiguous();
  u->assign(sample.data_ptr<float>(), sample.data_ptr<float>() + sample.numel());
  log_prob->assign(logp.data_ptr<float>(), logp.data_ptr<float>() + logp.numel());
  actions->assign(a.data_ptr<float>(), a.data_ptr<float>() + a.numel());
}

void MappoAgent::Distribution(const std::vector<float>& obs, int rows, std::vector<float>* mean,
                              std::vector<float>* log_std) {
  torch::NoGradGuard no_grad;
  const auto mu = impl_->Mean(Rows(obs, rows, impl_->d)).contiguous();
  mean->assign(mu.data_ptr<float>(), mu.data_ptr<float>() + mu.numel());
  const auto ls = impl_->LogStd().detach().contiguous();
  log_std->assign(ls.data_ptr<float>(), ls.data_ptr<float>() + 3);
}

void MappoAgent::Values(const std::vector<float>& value_in, int rows, std::vector<float>* values) {
  torch::NoGradGuard no_grad;
  const auto v = impl_->Value(Rows(value_in, rows, impl_->v_dim)).contiguous();
  values->resize(rows);
  for (int r = 0; r < rows; ++r) {
    const float x = v.data_ptr<float>()[r];
    (*values)[r] = config_.value_norm ? impl_->value_norm.Denormalize(x) : x;
  }
}

PpoStats MappoAgent::Losses(const PpoBatch& batch) {
  Impl& m = *impl_;
  const int64_t s = batch.size;
  Impl::Tensors t{Rows(batch.obs, s, m.d),
                  Rows(batch.value_in, s, m.v_dim),
                  Rows(batch.u, s, 3),
                  Rows(batch.log_prob, s, 1).reshape({-1}),
                  Rows(batch.advantage, s, 1).reshape({-1}),
                  Rows(batch.ret, s, 1).reshape({-1})};
  if (config_.value_norm) {
    const float mean = static_cast<float>(m.value_norm.mean());
    const float sd = static_cast<float>(m.value_norm.stddev());
    t.target = (t.target - mean) / sd;
  }
  PpoStats stats;
  torch::NoGradGuard no_grad;
  m.Loss(config_, t, &stats);
  stats.log_std = m.LogStd().mean().item<double>();
  return stats;
}

absl::Status MappoAgent::BroadcastParameters() {
  if (collective_ == nullptr || !collective_->distributed()) return absl::OkStatus();
  RETURN_IF_ERROR(BroadcastTensors(collective_, impl_->Parameters()));
  std::string norm = impl_->value_norm.Save();
  RETURN_IF_ERROR(collective_->Broadcast(&norm));
  return impl_->value_norm.Restore(norm);
}

absl::StatusOr<std::vector<uint64_t>> MappoAgent::AlignParameters() {
  if (collective_ == nullptr || !collective_->distributed()) return std::vector<uint64_t>();
  ASSIGN_OR_RETURN(const std::vector<std::string> all,
                   collective_->AllGather(std::to_string(ParameterDigest())));
  bool same = true;
  std::vector<uint64_t> digests;
  for (const std::string& text : all) {
    same = same && text == all.front();
    uint64_t digest = 0;
    if (!absl::SimpleAtoi(text, &digest)) {
      return absl::InternalError(absl::StrCat("parameter digest: a rank sent \"", text, "\""));
    }
    digests.push_back(digest);
  }
  if (same) return std::vector<uint64_t>();
  RETURN_IF_ERROR(BroadcastParameters());
  return digests;
}

uint64_t MappoAgent::ParameterDigest() const {
  uint64_t hash = 1469598103934665603ull;  // FNV-1a, 64 bits
  for (const auto& p : impl_->Parameters()) {
    const torch::Tensor t = p.detach().contiguous().to(torch::kCPU);
    const auto* bytes = static_cast<const unsigned char*>(t.data_ptr());
    const size_t n = static_cast<size_t>(t.numel()) * t.element_size();
    for (size_t i = 0; i < n; ++i) hash = (hash ^ bytes[i]) * 1099511628211ull;
  }
  return hash;
}

void MappoAgent::ReseedSampling(uint64_t seed) { impl_->rng.set_current_seed(seed); }

absl::StatusOr<PpoStats> MappoAgent::Learn(const PpoBatch& batch) {
  Impl& m = *impl_;
  const int64_t s = batch.size;
  const bool ranks = collective_ != nullptr && collective_->distributed();
  if (config_.value_norm && ranks) {
    const Sums mine = SumsOf(batch.ret);
    std::vector<double> moments{mine.sum, mine.sum_sq, mine.count};
    RETURN_IF_ERROR(collective_->AllReduceSum(&moments));
    if (moments[2] > 0)
      m.value_norm.UpdateMoments(moments[0] / moments[2], moments[1] / moments[2]);
  } else if (config_.value_norm) {
    m.value_norm.Update(batch.ret);
  }
  const auto obs = Rows(batch.obs, s, m.d), value_in = Rows(batch.value_in, s, m.v_dim),
             u = Rows(batch.u, s, 3), old_logp = Rows(batch.log_prob, s, 1).reshape({-1}),
             adv = Rows(batch.advantage, s, 1).reshape({-1});
  auto target = Rows(batch.ret, s, 1).reshape({-1});
  if (config_.value_norm) {
    target = (target - static_cast<float>(m.value_norm.mean())) /
             static_cast<float>(m.value_norm.stddev());
  }
  const int64_t per = std::max<int64_t>(1, s / config_.minibatches);
  PpoStats stats;
  int steps = 0;
  for (int epoch = 0; epoch < config_.epochs; ++epoch) {
    const auto order = epoch < static_cast<int>(batch.orders.size())
                           ? torch::tensor(batch.orders[epoch], torch::kLong)
                           : torch::randperm(s, m.rng, torch::kLong);
    for (int k = 0; k < config_.minibatches && (k + 1) * per <= s; ++k) {
      const auto idx = order.slice(0, k * per, (k + 1) * per);
      Impl::Tensors t{obs.index_select(0, idx), value_in.index_select(0, idx),
                      u.index_select(0, idx),   old_logp.index_select(0, idx),
                      adv.index_select(0, idx), target.index_select(0, idx)};
      std::array<double, 2> moments{};
      if (ranks) {
        ASSIGN_OR_RETURN(moments, UnionMoments(collective_, t.adv));
      }
      const auto loss = m.Loss(config_, t, &stats, ranks ? moments.data() : nullptr);
      m.opt.zero_grad();
      loss.backward();
      if (ranks) RETURN_IF_ERROR(AllReduceMeanGradients(collective_, m.Parameters()));
      if (config_.max_grad_norm > 0) {
        stats.grad_norm += torch::nn::utils::clip_grad_norm_(m.Parameters(), config_.max_grad_norm);
      }
      m.opt.step();
      ++m.updates;
      ++steps;
    }
  }
  if (steps > 0) {
    for (double* x : {&stats.policy_loss, &stats.value_loss, &stats.entropy, &stats.approx_kl,
                      &stats.clip_fraction, &stats.grad_norm}) {
      *x /= steps;
    }
  }
  torch::NoGradGuard no_grad;
  stats.log_std = m.LogStd().mean().item<double>();
  return stats;
}

absl::Status MappoAgent::Save(const std::string& dir) const {
  try {
    Impl& m = *impl_;
    torch::save(m.actor, dir + "/actor.pt");
    torch::save(m.value, dir + "/value.pt");
    torch::save(m.log_std, dir + "/log_std.pt");
    torch::save(m.opt, dir + "/opt.pt");
    torch::save(m.rng.get_state(), dir + "/torch_rng.pt");
    torch::save(torch::tensor({m.updates}), dir + "/updates.pt");
    m.input.Save(dir + "/actor_input.pt");
    std::ofstream norm(dir + "/value_norm.txt");
    norm << m.value_norm.Save() << "\n";
    std::ofstream state(dir + "/onpolicy_state.json");
    state << trainer_state_;
    if (!norm || !state) return absl::InternalError(absl::StrCat(dir, ": cannot write"));
  } catch (const std::exception& e) {
    return absl::InternalError(absl::StrCat(dir, ": saving the networks failed: ", e.what()));
  }
  return absl::OkStatus();
}

absl::Status MappoAgent::Load(const std::string& dir) {
  Impl& m = *impl_;
  std::vector<std::vector<int64_t>> before;
  for (const auto& p : m.Parameters()) before.push_back(p.sizes().vec());
  try {
    torch::load(m.actor, dir + "/actor.pt");
    torch::load(m.value, dir + "/value.pt");
    torch::Tensor log_std;
    torch::load(log_std, dir + "/log_std.pt");
    {
      torch::NoGradGuard no_grad;
      m.log_std.copy_(log_std);
    }
    torch::load(m.opt, dir + "/opt.pt");
    torch::Tensor rng;
    torch::load(rng, dir + "/torch_rng.pt");
    m.rng.set_state(rng);
    torch::Tensor updates;
    torch::load(updates, dir + "/updates.pt");
    m.updates = updates.item<int64_t>();
    RETURN_IF_ERROR(m.input.Load(dir + "/actor_input.pt"));
  } catch (const std::exception& e) {
    return absl::InvalidArgumentError(
        absl::StrCat(dir, ": loading the networks failed (different sizes?): ", e.what()));
  }
  std::vector<std::vector<int64_t>> after;
  for (const auto& p : m.Parameters()) after.push_back(p.sizes().vec());
  if (after != before) {
    return absl::InvalidArgumentError(absl::StrCat(
        dir, ": the saved networks have another shape (hidden size, hunters or observation)"));
  }
  std::ifstream norm(dir + "/value_norm.txt");
  std::string line;
  std::getline(norm, line);
  RETURN_IF_ERROR(m.value_norm.Restore(line));
  std::ifstream state(dir + "/onpolicy_state.json");
  std::stringstream text;
  text << state.rdbuf();
  trainer_state_ = text.str();
  return absl::OkStatus();
}

void MappoAgent::SetActorInput(const std::vector<float>& mean, const std::vector<float>& scale) {
  impl_->input.Set(mean, scale);
}

absl::Status MappoAgent::ExportActors(const std::string& path) const {
  Impl& m = *impl_;
  // A generator of its own: exporting draws nothing from the agent's.
  TeamMlp exported(NetworkLayout::kShared, m.h, m.d, config_.hidden, 6,
                   at::make_generator<at::CPUGeneratorImpl>(0));
  CopyParameters(m.actor, exported);
  {
    torch::NoGradGuard no_grad;
    const EnsembleLinear& head = exported->net->l3;
    head->weight.slice(2, 3, 6).zero_();
    head->bias.slice(2, 3, 6).copy_(m.LogStd().detach().reshape({1, 1, 3}));
  }
  return WriteExportedActors(exported, m.input, path);
}

double MappoAgent::ParameterChecksum() const {
  torch::NoGradGuard no_grad;
  double sum = 0.0;
  for (const auto& p : impl_->Parameters()) sum += p.pow(2).sum().item<double>();
  return sum;
}

int64_t MappoAgent::num_updates() const { return impl_->updates; }

}  // namespace auvhunt::learner

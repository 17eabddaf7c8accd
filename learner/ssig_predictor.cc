#include "learner/ssig_predictor.h"

#include <torch/torch.h>

#include <cmath>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include "common/status_macros.h"
#include "learner/group_pair_buffer.h"
#include "learner/torch_layers.h"

namespace auvhunt::learner {
namespace {

// The transition Π(u′|u) is Gaussian with mean u + kTransitionStep·tanh(MLP(u))
// and a fixed standard deviation (the reference's default variance 0.01). A
// learned σ is pushed up by the log Π term of the bound and held back only
// by the σ² penalty; with σ fixed the penalty is a constant and is left out,
// and the mean that prediction rolls forward stays the transition's mode.
constexpr double kTransitionStd = 0.1;
constexpr double kTransitionStep = 0.1;
constexpr double kLogVarMin = -10.0, kLogVarMax = 4.0;  // posterior log-variance clamp
// Adam on the latents during the fit.
constexpr double kFitBeta1 = 0.9, kFitBeta2 = 0.999, kFitEps = 1e-8;

// in → hidden → hidden → out; LeakyReLU(slope) between layers (slope 0 = ReLU).
torch::nn::Sequential MakeMlp(int in, int hidden, int out, double slope, at::Generator rng) {
  torch::nn::Sequential net;
  auto activation = [&] {
    if (slope == 0.0) {
      net->push_back(torch::nn::ReLU());
    } else {
      net->push_back(torch::nn::LeakyReLU(torch::nn::LeakyReLUOptions().negative_slope(slope)));
    }
  };
  net->push_back(SeededLinear(in, hidden, rng));
  activation();
  net->push_back(SeededLinear(hidden, hidden, rng));
  activation();
  net->push_back(SeededLinear(hidden, out, rng));
  return net;
}

// Σ over columns of log N(x; mean, exp(log_var)), per row.
torch::Tensor GaussianLogDensity(const torch::Tensor& x, const torch::Tensor& mean,
                                 const torch::Tensor& log_var) {
  return (-0.5 * (std::log(2.0 * M_PI) + log_var) - (x - mean).pow(2) / (2.0 * log_var.exp()))
      .sum(1);
}

// Everything that learns or is saved: networks, optimisers, pairs, RNG, counters.
struct SsigModel {
  explicit SsigModel(const GroupPredictorConfig& c)
      : rng(at::make_generator<at::CPUGeneratorImpl>(c.seed)),
        generator(MakeMlp(c.noise_dim + 2 * c.code_dim, c.hidden, 2 * c.state_dim, 0.0, rng)),
        discriminator(MakeMlp(2 * c.state_dim, c.hidden, 1, 0.2, rng)),
        posterior(MakeMlp(c.state_dim, c.hidden, 2 * c.code_dim, 0.0, rng)),
        transition(MakeMlp(c.code_dim, c.hidden, c.code_dim, 0.0, rng)),
        generator_opt(GeneratorSideParameters(),
                      torch::optim::AdamOptions(c.lr).betas(std::make_tuple(0.5, 0.999))),
        discriminator_opt(discriminator->parameters(),
                          torch::optim::AdamOptions(c.lr).betas(std::make_tuple(0.5, 0.999))),
        pairs(c.capacity, c.state_dim) {}

  // G, ρ and Π minimise one loss with one optimiser, as in the reference.
  std::vector<torch::Tensor> GeneratorSideParameters() const {
    std::vector<torch::Tensor> out;
    for (const auto* net : {&generator, &posterior, &transition}) {
      for (const auto& p : (*net)->parameters()) out.push_back(p);
    }
    return out;
  }

  // What a checkpoint holds (files ssig_generator.pt, ...).
  ModuleFiles Files() {
    return {{{"generator", generator},
             {"discriminator", discriminator},
             {"posterior", posterior},
             {"transition", transition}},
            {{"generator_opt", &generator_opt}, {"discriminator_opt", &discriminator_opt}},
            &rng,
            &pairs,
            &train_steps};
  }

  // Mean of Π(·|u).
  torch::Tensor TransitionMean(const torch::Tensor& u) {
    return u + kTransitionStep * torch::tanh(transition->forward(u));
  }

  // ρ(·|s): mean and clamped log-variance, each [rows][code_dim].
  std::pair<torch::Tensor, torch::Tensor> Posterior(const torch::Tensor& s) {
    const auto out = posterior->forward(s);
    const int64_t k = out.size(1) / 2;
    return {out.slice(1, 0, k), out.slice(1, k, 2 * k).clamp(kLogVarMin, kLogVarMax)};
  }

  at::Generator rng;
  torch::nn::Sequential generator, discriminator, posterior, transition;
  torch::optim::Adam generator_opt, discriminator_opt;
  GroupPairBuffer pairs;
  int64_t train_steps = 0;
};

class SsigPredictor final : public GroupPredictor {
 public:
  explicit SsigPredictor(const GroupPredictorConfig& config)
      : config_(config), model_(std::make_unique<SsigModel>(config)) {}

  const GroupPredictorConfig& config() const override { return config_; }

  void AddPair(const float* state, const float* next_state) override {
    model_->pairs.Add(state, next_state);
  }
  int64_t num_pairs() const override { return model_->pairs.total_added(); }
  int64_t num_train_steps() const override { return model_->train_steps; }

  GroupTrainStats TrainStep() override;
  void Predict(const float* state, const float* next_state, int count, int horizon, float* out,
               uint8_t* accepted) override;
  absl::Status Save(const std::string& dir) const override;
  absl::Status Load(const std::string& dir) override;

 private:
  GroupPredictorConfig config_;
  std::unique_ptr<SsigModel> model_;
};

GroupTrainStats SsigPredictor::TrainStep() {
  SsigModel& m = *model_;
  const int64_t b = config_.batch_size, d = config_.state_dim, k = config_.code_dim;
  if (m.pairs.size() < b) return {};

  // Real pairs, sampled uniformly with replacement.
  const auto [real_s, real_next] = SamplePairs(m.pairs, b, m.rng);
  const auto real = torch::cat({real_s, real_next}, 1);

  // Generated pairs: u ~ U(−1, 1)^k, u′ ~ Π(·|u) (reparameterised), z ~ N(0, I).
  const auto u = torch::rand({b, k}, m.rng) * 2.0 - 1.0;
  const auto transition_mean = m.TransitionMean(u);
  const auto u_next = transition_mean + kTransitionStd * torch::randn({b, k}, m.rng);
  const auto z = torch::randn({b, config_.noise_dim}, m.rng);
  const auto fake = m.generator->forward(torch::cat({z, u, u_next}, 1));
  const auto ones = torch::ones({b, 1}), zeros = torch::zeros({b, 1});

  // Discriminator: real pairs → 1, generated → 0.
  const auto d_loss =
      torch::binary_cross_entropy_with_logits(m.discriminator->forward(real), ones) +
      torch::binary_cross_entropy_with_logits(m.discriminator->forward(fake.detach()), zeros);
  m.discriminator_opt.zero_grad();
  d_loss.backward();
  m.discriminator_opt.step();

  // G, ρ, Π: non-saturating GAN loss + λ·[(−log ρ(u|ŝ) + log P(u)) +
  // (−log ρ(u′|ŝ′) + log Π(u′|u))].
  const auto gan_loss =
      torch::binary_cross_entropy_with_logits(m.discriminator->forward(fake), ones);
  const auto [mean, log_var] = m.Posterior(torch::cat({fake.slice(1, 0, d), fake.slice(1, d)}, 0));
  const auto log_rho = GaussianLogDensity(torch::cat({u, u_next}, 0), mean, log_var);
  const auto log_rho_u = log_rho.slice(0, 0, b), log_rho_next = log_rho.slice(0, b);
  const double log_prior = -static_cast<double>(k) * std::log(2.0);
  const auto log_transition = GaussianLogDensity(
      u_next, transition_mean, torch::full_like(u_next, 2.0 * std::log(kTransitionStd)));
  const auto info = ((-log_rho_u + log_prior) + (-log_rho_next + log_transition)).mean();
  const auto g_loss = gan_loss + config_.info_weight * info;
  m.generator_opt.zero_grad();
  g_loss.backward();
  m.generator_opt.step();

  ++m.train_steps;
  GroupTrainStats stats;
  stats.generator_loss = g_loss.item<double>();
  stats.discriminator_loss = d_loss.item<double>();
  stats.info_loss = (-(log_rho_u + log_rho_next)).mean().item<double>();
  return stats;
}

void SsigPredictor::Predict(const float* state, const float* next_state, int count, int horizon,
                            float* out, uint8_t* accepted) {
  const int64_t n = count, d = config_.state_dim;
  if (count <= 0) return;
  if (horizon <= 0) {
    std::memcpy(out, next_state, n * d * sizeof(float));
    std::memset(accepted, 1, n);
    return;
  }
  SsigModel& m = *model_;
  torch::NoGradGuard no_grad;
  const auto s = torch::from_blob(const_cast<float*>(state), {n, d});
  const auto s_next = torch::from_blob(const_cast<float*>(next_state), {n, d});
  const auto target = torch::cat({s, s_next}, 1);

  // Warm start: ρ's means on state and next_state, z = 0.
  const auto warm = m.Posterior(torch::cat({s, s_next}, 0)).first;
  std::vector<torch::Tensor> latents = {torch::zeros({n, config_.noise_dim}),
                                        warm.slice(0, 0, n).clone(), warm.slice(0, n).clone()};
  auto decode = [&] { return m.generator->forward(torch::cat(latents, 1)); };

  // Fit: Adam on (z, u, u′) against ‖(state, next_state) − G(z, u, u′)‖²;
  // autograd::grad reaches only the latents, so the networks get no gradient.
  std::vector<torch::Tensor> first(3), second(3);
  for (int i = 0; i < 3; ++i) {
    first[i] = torch::zeros_like(latents[i]);
    second[i] = torch::zeros_like(latents[i]);
  }
  for (int step = 1; step <= config_.fit_steps; ++step) {
    std::vector<torch::Tensor> grads;
    {
      torch::AutoGradMode enable_grad(true);
      for (auto& l : latents) l.requires_grad_(true);
      const auto loss = (decode() - target).pow(2).sum();
      grads = torch::autograd::grad({loss}, latents, /*grad_outputs=*/{}, /*retain_graph=*/false,
                                    /*create_graph=*/false, /*allow_unused=*/true);
      for (auto& l : latents) l = l.detach();
    }
    const double correction1 = 1.0 - std::pow(kFitBeta1, step);
    const double correction2 = 1.0 - std::pow(kFitBeta2, step);
    for (int i = 0; i < 3; ++i) {
      if (!grads[i].defined()) continue;
      first[i].mul_(kFitBeta1).add_(grads[i], 1.0 - kFitBeta1);
      second[i].mul_(kFitBeta2).addcmul_(grads[i], grads[i], 1.0 - kFitBeta2);
      latents[i].sub_(config_.fit_lr * (first[i] / correction1) /
                      ((second[i] / correction2).sqrt() + kFitEps));
    }
  }
  const auto error = (decode() - target).pow(2).sum(1).sqrt();
  const auto accept = error < config_.accept_epsilon;

  // Roll Π's mean forward from u′: (u_{h−1}, u_h), then decode the s′ half.
  torch::Tensor previous = latents[1], current = latents[2];
  for (int step = 0; step < horizon; ++step) {
    previous = current;
    current = m.TransitionMean(current);
  }
  const auto predicted =
      m.generator->forward(torch::cat({latents[0], previous, current}, 1)).slice(1, d);
  const auto result = torch::where(accept.unsqueeze(1), predicted, s_next).contiguous();
  std::memcpy(out, result.data_ptr<float>(), n * d * sizeof(float));
  const auto flags = accept.to(torch::kUInt8).contiguous();
  std::memcpy(accepted, flags.data_ptr<uint8_t>(), n);
}

absl::Status SsigPredictor::Save(const std::string& dir) const {
  return SaveModules(dir, "ssig", model_->Files());
}

absl::Status SsigPredictor::Load(const std::string& dir) {
  // Into a fresh model, swapped in only when everything matched.
  auto fresh = std::make_unique<SsigModel>(config_);
  RETURN_IF_ERROR(
      LoadModules(dir, "ssig", "hidden, state_dim, code_dim or noise_dim", fresh->Files()));
  model_ = std::move(fresh);
  return absl::OkStatus();
}

}  // namespace

std::unique_ptr<GroupPredictor> MakeSsigPredictor(const GroupPredictorConfig& config) {
  return std::make_unique<SsigPredictor>(config);
}

}  // namespace auvhunt::learner

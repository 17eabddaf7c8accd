#include "learner/ppo_math.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace auvhunt::learner {

void ComputeGae(const GaeInputs& in, std::vector<float>* advantages, std::vector<float>* returns) {
  const size_t j_count = static_cast<size_t>(in.streams);
  advantages->assign(static_cast<size_t>(in.steps) * j_count, 0.0f);
  returns->assign(advantages->size(), 0.0f);
  std::vector<double> next_advantage(j_count, 0.0);
  for (int t = in.steps - 1; t >= 0; --t) {
    for (size_t j = 0; j < j_count; ++j) {
      const size_t at = static_cast<size_t>(t) * j_count + j;
      const double bootstrap = in.terminated[at] ? 0.0 : in.gamma * in.next_value[at];
      const double delta = in.reward[at] + bootstrap - in.value[at];
      const double carry = in.ended[at] ? 0.0 : in.gamma * in.lambda * next_advantage[j];
      const double a = delta + carry;
      next_advantage[j] = a;
      (*advantages)[at] = static_cast<float>(a);
      (*returns)[at] = static_cast<float>(a + in.value[at]);
    }
  }
}

Sums SumsOf(const std::vector<float>& values) {
  Sums s;
  for (float x : values) {
    s.sum += x;
    s.sum_sq += static_cast<double>(x) * x;
  }
  s.count = static_cast<double>(values.size());
  return s;
}

void ValueNorm::Update(const std::vector<float>& targets) {
  if (targets.empty()) return;
  const Sums s = SumsOf(targets);
  UpdateMoments(s.sum / s.count, s.sum_sq / s.count);
}

void ValueNorm::UpdateMoments(double batch_mean, double batch_mean_sq) {
  mean_ = beta_ * mean_ + (1 - beta_) * batch_mean;
  mean_sq_ = beta_ * mean_sq_ + (1 - beta_) * batch_mean_sq;
  debias_ = beta_ * debias_ + (1 - beta_);
}

double ValueNorm::mean() const { return debias_ > 0 ? mean_ / std::max(debias_, 1e-5) : 0.0; }

double ValueNorm::stddev() const {
  if (debias_ <= 0) return 1.0;
  const double m = mean();
  const double var = mean_sq_ / std::max(debias_, 1e-5) - m * m;
  return std::max(std::sqrt(std::max(var, 0.0)), 1e-2);
}

std::string ValueNorm::Save() const {
  std::ostringstream out;
  out.precision(17);
  out << mean_ << " " << mean_sq_ << " " << debias_;
  return out.str();
}

absl::Status ValueNorm::Restore(const std::string& text) {
  std::istringstream in(text);
  double m = 0, s = 0, d = 0;
  if (!(in >> m >> s >> d) || !std::isfinite(m) || !std::isfinite(s) || !std::isfinite(d)) {
    return absl::InvalidArgumentError("value_norm: unreadable statistics");
  }
  mean_ = m;
  mean_sq_ = s;
  debias_ = d;
  return absl::OkStatus();
}

double GaussianLogProb(const float* u, const float* mean, const float* log_std, int dims) {
  double logp = 0.0;
  for (int k = 0; k < dims; ++k) {
    const double z = (u[k] - mean[k]) / std::exp(static_cast<double>(log_std[k]));
    logp += -0.5 * z * z - log_std[k] - 0.5 * std::log(2 * M_PI);
  }
  return logp;
}

double GaussianEntropy(const float* log_std, int dims) {
  double h = 0.0;
  for (int k = 0; k < dims; ++k) h += 0.5 + 0.5 * std::log(2 * M_PI) + log_std[k];
  return h;
}

double ClippedSurrogateLoss(const std::vector<float>& ratio, const std::vector<float>& advantage,
                            double clip) {
  double sum = 0.0;
  for (size_t i = 0; i < ratio.size(); ++i) {
    const double r = ratio[i], a = advantage[i];
    sum += std::min(r * a, std::clamp(r, 1 - clip, 1 + clip) * a);
  }
  return ratio.empty() ? 0.0 : -sum / static_cast<double>(ratio.size());
}

double HuberLoss(const std::vector<float>& error, double delta) {
  double sum = 0.0;
  for (float e : error) {
    const double a = std::abs(e);
    sum += a <= delta ? 0.5 * a * a : delta * (a - 0.5 * delta);
  }
  return error.empty() ? 0.0 : sum / static_cast<double>(error.size());
}

}  // namespace auvhunt::learner

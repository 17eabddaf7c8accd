#include "sim/acoustic_links.h"

#include <algorithm>

namespace auvhunt::sim {
namespace {

// Keeps the link stream apart from the episode's own draws of the same seed.
constexpr uint64_t kLinkStream = 0x6c696e6b73ULL;  // "links"

}  // namespace

AcousticLinks::AcousticLinks(const DelayConfig& config, int num_hunters)
    : config_(config),
      num_hunters_(num_hunters),
      newest_(num_hunters * num_hunters, -1),
      queue_(num_hunters * num_hunters) {}

void AcousticLinks::Reset(uint64_t seed) {
  t_ = 0;
  std::fill(newest_.begin(), newest_.end(), -1);
  for (auto& q : queue_) q.clear();
  if (IsUniform(config_)) return;
  rng_.seed(seed ^ kLinkStream);
  Send();
  Deliver();
}

void AcousticLinks::Advance() {
  ++t_;
  if (IsUniform(config_)) return;
  Send();
  Deliver();
}

void AcousticLinks::Send() {
  if (t_ % config_.update_period != 0) return;
  std::bernoulli_distribution lost(config_.loss_probability);
  std::uniform_int_distribution<int> extra(0, config_.extra_latency_max);
  for (int j = 0; j < num_hunters_; ++j) {
    for (int i = 0; i < num_hunters_; ++i) {
      if (i == j) continue;
      const bool drop = config_.loss_probability > 0.0 && lost(rng_);
      const int late = config_.extra_latency_max > 0 ? extra(rng_) : 0;
      if (!drop) queue_[Link(i, j)].push_back({t_, t_ + config_.latency + late});
    }
  }
}

void AcousticLinks::Deliver() {
  for (size_t link = 0; link < queue_.size(); ++link) {
    auto& q = queue_[link];
    auto due = [&](const InFlight& p) { return p.arrives <= t_; };
    for (const InFlight& p : q) {
      if (due(p)) newest_[link] = std::max(newest_[link], p.sent);
    }
    q.erase(std::remove_if(q.begin(), q.end(), due), q.end());
  }
}

int AcousticLinks::ObservedStep(int receiver, int sender) const {
  if (IsUniform(config_)) return sim::ObservedStep(config_, t_);
  if (t_ < config_.latency) return config_.warmup == Warmup::kTrue ? t_ : 0;
  return std::max(newest_[Link(receiver, sender)], 0);
}

}  // namespace auvhunt::sim

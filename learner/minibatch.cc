#include "learner/minibatch.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

namespace auvhunt::learner {

double DemoConfig::BcWeightAt(int episodes) const {
  if (bc_anneal_episodes <= 0) return bc_weight;
  return bc_weight * std::max(0.0, 1.0 - static_cast<double>(episodes) / bc_anneal_episodes);
}

absl::Status DemoConfig::Validate() const {
  if (!(fraction >= 0.0 && fraction <= 1.0)) {
    return absl::InvalidArgumentError("demo_fraction: must be in [0, 1]");
  }
  if (pretrain_actor_steps < 0 || pretrain_actor_steps > 10000000) {
    return absl::InvalidArgumentError("pretrain_actor_steps: must be in [0, 10000000]");
  }
  if (pretrain_critic_steps < 0 || pretrain_critic_steps > 10000000) {
    return absl::InvalidArgumentError("pretrain_critic_steps: must be in [0, 10000000]");
  }
  if (!(bc_weight >= 0.0 && bc_weight <= 1000.0)) {
    return absl::InvalidArgumentError("bc_weight: must be in [0, 1000]");
  }
  if (bc_anneal_episodes < 0) return absl::InvalidArgumentError("bc_anneal_episodes: must be >= 0");
  return absl::OkStatus();
}

MinibatchSampler::MinibatchSampler(const sim::EnvSpec& spec, bool central, const DemoConfig& demos)
    : codec_(spec),
      num_hunters_(spec.num_hunters),
      global_dim_(spec.global_state_size()),
      central_(central),
      demos_(demos) {}

int MinibatchSampler::FromDemos(int size) const {
  return demos_.active() ? static_cast<int>(std::lround(demos_.fraction * size)) : 0;
}

bool MinibatchSampler::Ready(const ReplayBuffer& online, int size) const {
  const int from_demos = FromDemos(size);
  return from_demos == size || online.size() >= std::max(1, size - from_demos);
}

void MinibatchSampler::Sample(const ReplayBuffer& online, int size, std::mt19937_64* rng,
                              TransitionBatch* batch) {
  const int from_demos = FromDemos(size);
  const int from_online = size - from_demos;
  if (from_online > 0) {
    online.Sample(from_online, rng, batch);
  } else {
    *batch = TransitionBatch{};
  }
  if (from_demos > 0) {
    batch->demo.assign(from_online, 0.0f);
    demos_.rows->Sample(from_demos, rng, &demo_part_);
    demo_part_.demo.assign(from_demos, 1.0f);
    // With labelled online rows the demo rows' labels are their own actions.
    demo_part_.label = batch->label.empty() ? std::vector<float>() : demo_part_.action;
    AppendBatch(demo_part_, batch);
  }
  FillCentral(batch);
}

void MinibatchSampler::SampleDemos(int size, std::mt19937_64* rng, TransitionBatch* batch) {
  demos_.rows->Sample(size, rng, batch);
  batch->demo.assign(size, 1.0f);
  FillCentral(batch);
}

void MinibatchSampler::FillCentral(TransitionBatch* batch) const {
  if (!central_) return;
  const int c = codec_.central_state_size(), h = num_hunters_;
  batch->central.resize(static_cast<size_t>(batch->size) * h * c);
  batch->next_central.resize(batch->central.size());
  for (int b = 0; b < batch->size; ++b) {
    const float* g = batch->global.data() + static_cast<size_t>(b) * global_dim_;
    const float* g2 = batch->next_global.data() + static_cast<size_t>(b) * global_dim_;
    for (int i = 0; i < h; ++i) {
      const size_t at = (static_cast<size_t>(b) * h + i) * c;
      codec_.CentralState(g, i, batch->central.data() + at);
      codec_.CentralState(g2, i, batch->next_central.data() + at);
    }
  }
}

void Pretrain(const DemoConfig& demos, int batch_size, MinibatchSampler* sampler, TeamAgent* agent,
              std::mt19937_64* rng, bool quiet) {
  if (!demos.active()) return;
  using Clock = std::chrono::steady_clock;
  TransitionBatch batch;
  const auto start = Clock::now();
  double loss = 0.0;
  for (int k = 0; k < demos.pretrain_actor_steps; ++k) {
    sampler->SampleDemos(batch_size, rng, &batch);
    loss = agent->PretrainActor(batch);
    if (!quiet && ((k + 1) % 1000 == 0 || k + 1 == demos.pretrain_actor_steps)) {
      std::fprintf(stderr, "  cloning %d/%d: loss %.3f per hunter\n", k + 1,
                   demos.pretrain_actor_steps, loss);
    }
  }
  UpdateOptions critic_only;
  critic_only.critic_only = true;
  UpdateStats stats;
  for (int k = 0; k < demos.pretrain_critic_steps; ++k) {
    sampler->SampleDemos(batch_size, rng, &batch);
    stats = agent->Update(batch, critic_only);
    if (!quiet && ((k + 1) % 1000 == 0 || k + 1 == demos.pretrain_critic_steps)) {
      std::fprintf(stderr, "  critic pretraining %d/%d: TD loss %.3f\n", k + 1,
                   demos.pretrain_critic_steps, stats.critic_loss);
    }
  }
  if (!quiet && demos.pretrain_actor_steps + demos.pretrain_critic_steps > 0) {
    std::fprintf(stderr, "  pretraining took %.0f s\n",
                 std::chrono::duration<double>(Clock::now() - start).count());
  }
}

}  // namespace auvhunt::learner

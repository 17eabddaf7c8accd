// One 6-hunter SAC update (loop vs ensemble vs shared networks; paper and
// independent critics) and acting, with a 256³ sgemm under the same thread
// settings in the same run for reference.
#include <benchmark/benchmark.h>

#include <random>

#include "learner/cpu_threads.h"
#include "learner/replay_buffer.h"
#include "learner/sac_agent.h"

namespace auvhunt::learner {
namespace {

constexpr int kHunters = 6, kObs = 40;

TransitionBatch RandomBatch(int b) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(-1, 1);
  TransitionBatch t;
  t.size = b;
  for (auto* v : {&t.obs, &t.next_obs}) {
    v->resize(b * kHunters * kObs);
    for (auto& x : *v) x = u(rng);
  }
  t.action.resize(b * kHunters * 3);
  for (auto& x : t.action) x = u(rng);
  t.reward.resize(b * kHunters);
  for (auto& x : t.reward) x = u(rng);
  t.done.assign(b, 0.0f);
  return t;
}

void BM_SacUpdate(benchmark::State& state) {
  ThreadPolicy threads;
  threads.openblas_threads = static_cast<int>(state.range(3));
  ApplyThreadPolicy(threads);
  SacConfig config;
  config.layout = static_cast<NetworkLayout>(state.range(0));
  config.critic = static_cast<CriticInput>(state.range(1));
  config.hidden = static_cast<int>(state.range(2));
  config.batch_size = 256;
  SacAgent agent(kHunters, kObs, config, 1);
  const TransitionBatch batch = RandomBatch(config.batch_size);
  for (auto _ : state) benchmark::DoNotOptimize(agent.Update(batch));
  // Forward + backward matmul FLOPs of one update, roughly: 3 passes (target,
  // critic, actor) × 2 critics + actor, each ≈ 2·B·H·(in·h + h·h + h·out),
  // backward ≈ 2× forward for the trained nets.
  const double b = 256, h = config.hidden, c_in = kObs + (state.range(1) == 0 ? 18 : 3);
  const double critic = 2 * b * kHunters * (c_in * h + h * h + h);
  const double actor = 2 * b * kHunters * (kObs * h + h * h + h * 6);
  const double flops = 2 * critic /*target*/ + 2 * critic * 3 /*train*/ + 2 * critic /*actor's Q*/ +
                       actor * 2 /*sample next, sample now*/ + actor * 2 /*actor backward*/;
  state.counters["GFLOP/s"] =
      benchmark::Counter(flops * state.iterations() / 1e9, benchmark::Counter::kIsRate);
  state.SetLabel(std::string(NetworkLayoutName(config.layout)) + "/" +
                 CriticInputName(config.critic) + "/h" + std::to_string(config.hidden) +
                 "/openblas" + std::to_string(threads.openblas_threads));
}
BENCHMARK(BM_SacUpdate)
    ->ArgsProduct({{0, 1, 2}, {0, 1}, {256}, {1, 2}})
    ->ArgsProduct({{0, 1, 2}, {0}, {64, 128}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_Sgemm256(benchmark::State& state) {
  ApplyThreadPolicy(ThreadPolicy{});
  for (auto _ : state) benchmark::DoNotOptimize(CheckBlas());
  const BlasReport r = CheckBlas();
  state.counters["GFLOP/s"] = r.gflops;
  state.SetLabel(r.library);
}
BENCHMARK(BM_Sgemm256)->Iterations(3);

void BM_ActEightEnvs(benchmark::State& state) {
  ApplyThreadPolicy(ThreadPolicy{});
  SacConfig config;
  config.hidden = static_cast<int>(state.range(0));
  SacAgent agent(kHunters, kObs, config, 1);
  std::vector<float> obs(8 * kHunters * kObs, 0.1f), actions;
  for (auto _ : state) agent.Act(obs, 8, false, &actions);
}
BENCHMARK(BM_ActEightEnvs)->Arg(128)->Arg(256)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace auvhunt::learner

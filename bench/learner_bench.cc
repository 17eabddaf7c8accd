// One 6-hunter SAC update (loop vs ensemble vs shared networks; paper and
// independent critics; the bootstrap preset's central critic), MADDPG's
// update beside SAC's, DAgger's imitation update and acting, with a 256³
// sgemm under the same thread settings in the same run for reference; the
// learned group predictors' (ssig, mlp) training step and prediction.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <memory>
#include <random>
#include <vector>

#include "learner/cpu_threads.h"
#include "learner/group_predictor.h"
#include "learner/group_predictor_factory.h"
#include "learner/maddpg_agent.h"
#include "learner/mappo_agent.h"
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

// The bootstrap preset's update: shared networks, hidden 128, the central
// critic (with and without LayerNorm) and the Q-filtered cloning term on
// half the rows, against the paper critic of the same size.
void BM_SacUpdateBootstrap(benchmark::State& state) {
  ApplyThreadPolicy(ThreadPolicy{});
  const bool central = state.range(0) != 0, layer_norm = state.range(1) != 0;
  SacConfig config;
  config.hidden = 128;
  config.critic = central ? CriticInput::kCentral : CriticInput::kPaper;
  config.critic_layer_norm = layer_norm;
  const int c = 8 * kHunters + 7;
  SacAgent agent(kHunters, kObs, config, 1, c);
  TransitionBatch batch = RandomBatch(config.batch_size);
  std::mt19937 rng(2);
  std::uniform_real_distribution<float> u(-1, 1);
  for (auto* v : {&batch.central, &batch.next_central}) {
    v->resize(static_cast<size_t>(config.batch_size) * kHunters * c);
    for (auto& x : *v) x = u(rng);
  }
  batch.demo.assign(config.batch_size, 0.0f);
  std::fill(batch.demo.begin(), batch.demo.begin() + config.batch_size / 2, 1.0f);
  UpdateOptions options;
  options.bc_weight = state.range(2) != 0 ? 5.0 : 0.0;
  for (auto _ : state) benchmark::DoNotOptimize(agent.Update(batch, options));
  state.SetLabel(std::string(central ? "central" : "paper") + (layer_norm ? "+layernorm" : "") +
                 (options.bc_weight > 0 ? "+qfilter" : ""));
}
BENCHMARK(BM_SacUpdateBootstrap)
    ->Args({0, 0, 0})
    ->Args({1, 0, 0})
    ->Args({1, 1, 0})
    ->Args({1, 1, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// MADDPG's update against SAC's at the same sizes (hidden 128 and 256,
// batch 256): shared networks (the default) or an ensemble, MADDPG's joint
// critic or its global variant, and SAC's paper critic beside them.
void BM_MaddpgUpdate(benchmark::State& state) {
  ApplyThreadPolicy(ThreadPolicy{});
  SacConfig config;
  config.hidden = static_cast<int>(state.range(0));
  config.layout = static_cast<NetworkLayout>(state.range(1));
  const int learner = static_cast<int>(state.range(2));  // 0 joint, 1 global, 2 SAC paper
  config.critic = learner == 0   ? CriticInput::kJoint
                  : learner == 1 ? CriticInput::kGlobal
                                 : CriticInput::kPaper;
  const int c = 8 * kHunters + 7;
  std::unique_ptr<TeamAgent> agent;
  if (learner == 2) {
    agent = std::make_unique<SacAgent>(kHunters, kObs, config, 1, c);
  } else {
    agent = std::make_unique<MaddpgAgent>(kHunters, kObs, config, MaddpgConfig{}, 1, c);
  }
  TransitionBatch batch = RandomBatch(config.batch_size);
  std::mt19937 rng(2);
  std::uniform_real_distribution<float> u(-1, 1);
  for (auto* v : {&batch.central, &batch.next_central}) {
    v->resize(static_cast<size_t>(config.batch_size) * kHunters * c);
    for (auto& x : *v) x = u(rng);
  }
  for (auto _ : state) benchmark::DoNotOptimize(agent->Update(batch));
  state.SetLabel(std::string(learner == 2 ? "sac/" : "maddpg/") + CriticInputName(config.critic) +
                 "/" + NetworkLayoutName(config.layout) + "/h" + std::to_string(config.hidden));
}
BENCHMARK(BM_MaddpgUpdate)
    ->ArgsProduct({{128, 256}, {2, 1}, {0, 1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// DAgger's update: the actors alone (squared error plus the spread's
// likelihood, or the likelihood alone), shared networks of hidden 128 and 256.
void BM_DaggerUpdate(benchmark::State& state) {
  ApplyThreadPolicy(ThreadPolicy{});
  SacConfig config;
  config.hidden = static_cast<int>(state.range(0));
  SacAgent agent(kHunters, kObs, config, 1);
  TransitionBatch batch = RandomBatch(config.batch_size);
  for (auto& a : batch.action) a = std::clamp(a, -0.999f, 0.999f);
  const bool squared = state.range(1) != 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(squared ? agent.ImitationUpdate(batch)
                                     : agent.LikelihoodUpdate(batch));
  }
  state.SetLabel(std::string(squared ? "squared" : "likelihood") + "/h" +
                 std::to_string(config.hidden));
}
BENCHMARK(BM_DaggerUpdate)
    ->ArgsProduct({{128, 256}, {1, 0}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// One MAPPO Learn call on a rollout of `envs` envs × 128 steps × 6 hunters
// (the mappo preset: 64 envs, 5 epochs of 4 minibatches, hidden 128, value
// input 55 + 40 + 5); the rate is of env-steps (rollout rows / 6) learnt.
void BM_PpoLearn(benchmark::State& state) {
  ApplyThreadPolicy(ThreadPolicy{});
  const int envs = static_cast<int>(state.range(0)), steps = 128, v = 55 + kObs + 5;
  MappoConfig c;
  MappoAgent agent(kHunters, kObs, v, c, 1);
  std::mt19937 rng(2);
  std::normal_distribution<float> n(0, 1);
  PpoBatch b;
  b.size = static_cast<int64_t>(envs) * steps * kHunters;
  b.obs.resize(b.size * kObs);
  for (auto& x : b.obs) x = n(rng);
  b.value_in.resize(b.size * v);
  for (auto& x : b.value_in) x = n(rng);
  std::vector<float> actions;
  agent.Sample(b.obs, envs * steps, &b.u, &b.log_prob, &actions);
  b.advantage.resize(b.size);
  b.ret.resize(b.size);
  for (auto& x : b.advantage) x = n(rng);
  for (auto& x : b.ret) x = n(rng);
  for (auto _ : state) benchmark::DoNotOptimize(agent.Learn(b).ok());
  state.SetItemsProcessed(state.iterations() * envs * steps);
}
BENCHMARK(BM_PpoLearn)->Arg(64)->Unit(benchmark::kMillisecond)->Iterations(3);

// MAPPO's sampling for a batched step of 64 envs (the rollout's per-step
// torch cost).
void BM_PpoSample64(benchmark::State& state) {
  ApplyThreadPolicy(ThreadPolicy{});
  MappoConfig c;
  MappoAgent agent(kHunters, kObs, 100, c, 1);
  std::vector<float> obs(64 * kHunters * kObs, 0.1f), u, logp, a;
  for (auto _ : state) agent.Sample(obs, 64, &u, &logp, &a);
}
BENCHMARK(BM_PpoSample64)->Unit(benchmark::kMicrosecond);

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

// A group predictor of `kind` (default sizes) holding 1000 random pairs.
std::unique_ptr<GroupPredictor> FilledGroupPredictor(const char* kind) {
  GroupPredictorConfig config;
  config.kind = kind;
  auto predictor = std::move(MakeGroupPredictor(config)).value();
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(-1, 1);
  std::vector<float> s(config.state_dim), s_next(config.state_dim);
  for (int i = 0; i < 1000; ++i) {
    for (auto* v : {&s, &s_next})
      for (auto& x : *v) x = u(rng);
    predictor->AddPair(s.data(), s_next.data());
  }
  return predictor;
}

// One minibatch update (batch 100, hidden 128).
void GroupTrainStep(benchmark::State& state, const char* kind) {
  ApplyThreadPolicy(ThreadPolicy{});
  auto predictor = FilledGroupPredictor(kind);
  for (auto _ : state) benchmark::DoNotOptimize(predictor->TrainStep());
}
void BM_SsigTrainStep(benchmark::State& state) { GroupTrainStep(state, "ssig"); }
void BM_MlpTrainStep(benchmark::State& state) { GroupTrainStep(state, "mlp"); }
BENCHMARK(BM_SsigTrainStep)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_MlpTrainStep)->Unit(benchmark::kMicrosecond);

// Predict for state.range(0) rows, horizon 2 (ssig: default fit_steps).
void GroupPredict(benchmark::State& state, const char* kind) {
  ApplyThreadPolicy(ThreadPolicy{});
  auto predictor = FilledGroupPredictor(kind);
  for (int i = 0; i < 10; ++i) predictor->TrainStep();
  const int rows = static_cast<int>(state.range(0)), d = predictor->config().state_dim;
  std::vector<float> s(rows * d, 0.1f), s_next(rows * d, 0.2f), out(rows * d);
  std::vector<uint8_t> accepted(rows);
  for (auto _ : state) {
    predictor->Predict(s.data(), s_next.data(), rows, 2, out.data(), accepted.data());
    benchmark::DoNotOptimize(out.data());
  }
}
void BM_SsigPredict(benchmark::State& state) { GroupPredict(state, "ssig"); }
void BM_MlpPredict(benchmark::State& state) { GroupPredict(state, "mlp"); }
BENCHMARK(BM_SsigPredict)->Arg(8)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_MlpPredict)->Arg(8)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace auvhunt::learner

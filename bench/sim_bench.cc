// Environment stepping: one env step and batched steps at N = 1, 16, 64, 256,
// with the exact and the octree sonar, and on a lossy acoustic channel; the
// scripted hunters' action choice. Items/s = env-steps/s.
#include <benchmark/benchmark.h>

#include "geometry/obstacle_field.h"
#include "geometry/scenarios.h"
#include "sim/local_batched_env.h"
#include "sim/policy.h"
#include "sim/scripted_policy.h"

namespace auvhunt::sim {
namespace {

void StepBatch(benchmark::State& state, geometry::SonarBackend backend, bool lossy = false) {
  const int n = static_cast<int>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  geometry::WorldOptions options;
  options.sonar_backend = backend;
  auto world = *geometry::World::Build(*geometry::LoadScenario("training"), options);
  BatchConfig config;
  config.num_envs = n;
  config.num_threads = threads - 1;
  config.episode.jitter = true;
  if (lossy) {
    config.episode.delay.loss_probability = 0.5;
    config.episode.delay.extra_latency_max = 2;
  }
  auto env = *LocalBatchedEnv::Create(world, config);
  RandomPolicy policy(env->spec(), 1);
  BatchStep step;
  (void)env->Reset(&step);
  std::vector<float> actions;
  policy.Act(step, &actions);
  for (auto _ : state) {
    (void)env->Step(actions, &step);
  }
  state.SetItemsProcessed(state.iterations() * n);
  state.SetLabel(std::to_string(threads) + " thread(s)");
}

void BM_StepExact(benchmark::State& state) { StepBatch(state, geometry::SonarBackend::kExact); }
void BM_StepOctree(benchmark::State& state) { StepBatch(state, geometry::SonarBackend::kOctree); }
// Loss 0.5 and 0..2 steps of extra latency on every link (sim/acoustic_links.h).
void BM_StepExactLossy(benchmark::State& state) {
  StepBatch(state, geometry::SonarBackend::kExact, /*lossy=*/true);
}

BENCHMARK(BM_StepExact)
    ->Args({1, 1})
    ->Args({16, 1})
    ->Args({64, 1})
    ->Args({256, 1})
    ->Args({64, 2})
    ->Args({256, 2})
    ->UseRealTime();
BENCHMARK(BM_StepOctree)->Args({1, 1})->Args({16, 1})->Args({64, 1})->Args({256, 1})->UseRealTime();
BENCHMARK(BM_StepExactLossy)->Args({1, 1})->Args({64, 1})->UseRealTime();

// 64 envs on one thread, random hunters (new actions every step), on
// `training` with a dense field making arg(0) obstacles, per back-end.
void StepLarge(benchmark::State& state, geometry::SonarBackend backend) {
  const int obstacles = static_cast<int>(state.range(0));
  geometry::ObstacleFieldConfig field;
  field.count = obstacles - 6;
  const auto layout = *geometry::AddObstacleField(*geometry::LoadScenario("training"), field, 11);
  geometry::WorldOptions options;
  options.sonar_backend = backend;
  options.build_octree = false;
  auto world = *geometry::World::Build(layout, options);
  BatchConfig config;
  config.num_envs = 64;
  config.episode.jitter = true;
  auto env = *LocalBatchedEnv::Create(world, config);
  RandomPolicy policy(env->spec(), 1);
  BatchStep step;
  (void)env->Reset(&step);
  std::vector<float> actions;
  for (auto _ : state) {
    policy.Act(step, &actions);
    (void)env->Step(actions, &step);
  }
  state.SetItemsProcessed(state.iterations() * config.num_envs);
  state.SetLabel(std::to_string(obstacles) + " obstacles, " +
                 geometry::SonarBackendName(world->default_sonar_backend()));
}
void BM_StepLargeExact(benchmark::State& state) {
  StepLarge(state, geometry::SonarBackend::kExact);
}
void BM_StepLargeBullet(benchmark::State& state) {
  StepLarge(state, geometry::SonarBackend::kBullet);
}
void BM_StepLargeAuto(benchmark::State& state) { StepLarge(state, geometry::SonarBackend::kAuto); }
BENCHMARK(BM_StepLargeExact)->Arg(6)->Arg(64)->Arg(256)->Arg(1024)->Arg(4096)->UseRealTime();
BENCHMARK(BM_StepLargeBullet)->Arg(6)->Arg(64)->Arg(256)->Arg(1024)->Arg(4096)->UseRealTime();
BENCHMARK(BM_StepLargeAuto)->Arg(6)->Arg(16)->Arg(32)->Arg(64)->Arg(4096)->UseRealTime();

// The scripted hunters choosing a batch's actions (16 envs × 6 hunters) on
// test-a: what a DAgger teacher costs per step. Items/s = env-steps/s.
void ScriptedAct(benchmark::State& state, const std::string& variant) {
  const auto layout = *geometry::LoadScenario("test-a");
  auto world = *geometry::World::Build(layout);
  BatchConfig config;
  config.num_envs = 16;
  config.episode.jitter = true;
  auto env = *LocalBatchedEnv::Create(world, config);
  ScriptedPolicy policy(env->spec(), *ScriptedVariant(variant, layout.capture));
  BatchStep step;
  (void)env->Reset(&step);
  std::vector<float> actions;
  for (int t = 0; t < 60; ++t) {  // into the episode: obstacles remembered, a ring formed
    policy.Act(step, &actions);
    (void)env->Step(actions, &step);
  }
  for (auto _ : state) {
    policy.Act(step, &actions);
    benchmark::DoNotOptimize(actions.data());
  }
  state.SetItemsProcessed(state.iterations() * config.num_envs);
}
void BM_ScriptedAct(benchmark::State& state) { ScriptedAct(state, "scripted"); }
void BM_ScriptedV2Act(benchmark::State& state) { ScriptedAct(state, "scripted-v2"); }
BENCHMARK(BM_ScriptedAct);
BENCHMARK(BM_ScriptedV2Act);

}  // namespace
}  // namespace auvhunt::sim

// Planning: the validity check (exact box distance vs FCL sphere–box), one
// RRT-Connect / RRT* plan round an obstacle, and whole OMPL-policy episodes
// (episodes/s, plan time per hunter per replanning as counters).
#include <benchmark/benchmark.h>

#include <random>

#include "geometry/scenarios.h"
#include "planning/path_planner.h"
#include "planning/planner_policy.h"
#include "sim/evaluation.h"
#include "sim/local_batched_env.h"

namespace auvhunt::planning {
namespace {

std::shared_ptr<const geometry::World> Load(const char* name) {
  return *geometry::World::Build(*geometry::LoadScenario(name));
}

// Random points over the whole volume, or within 10 m of W1's inflated face.
void Validity(benchmark::State& state, ValidityBackend backend, bool near_w1) {
  auto world = Load("training");
  ValidityConfig config;
  config.backend = backend;
  ValidityChecker checker(*world, config);
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> xy(0.0, 500.0), z(0.0, 200.0), s(-10.0, 10.0);
  std::vector<Vec3> points(4096);
  for (auto& p : points) {
    p = near_w1 ? Vec3(160.0 + 4.0 * s(rng), 211.5 + 5.0 + s(rng), 100.0 + s(rng))
                : Vec3(xy(rng), xy(rng), z(rng));
  }
  size_t i = 0;
  int valid = 0;
  for (auto _ : state) {
    valid += checker.IsValid(points[i++ & 4095]);
  }
  benchmark::DoNotOptimize(valid);
  state.SetItemsProcessed(state.iterations());
}
void BM_ValidityExact(benchmark::State& s) { Validity(s, ValidityBackend::kExact, false); }
void BM_ValidityFcl(benchmark::State& s) { Validity(s, ValidityBackend::kFcl, false); }
void BM_ValidityExactNearW1(benchmark::State& s) { Validity(s, ValidityBackend::kExact, true); }
void BM_ValidityFclNearW1(benchmark::State& s) { Validity(s, ValidityBackend::kFcl, true); }
BENCHMARK(BM_ValidityExact);
BENCHMARK(BM_ValidityFcl);
BENCHMARK(BM_ValidityExactNearW1);
BENCHMARK(BM_ValidityFclNearW1);

// test-a: hunter A's start to the far side of W1 (200, 200), and the
// training cross-map query through W1 … W6.
void Plan(benchmark::State& state, PlannerType type, ValidityBackend backend) {
  auto world = Load("test-a");
  ValidityConfig config;
  config.backend = backend;
  ValidityChecker checker(*world, config);
  PathPlanner planner(checker);
  PlanRequest request;
  request.start = Vec3(200.0, 170.0, 90.0);
  request.goal = Vec3(200.0, 235.0, 90.0);
  request.planner = type;  // the default iteration budget
  uint32_t seed = 0;
  double length = 0.0, iterations = 0.0;
  int exact = 0;
  for (auto _ : state) {
    request.seed = ++seed;
    auto result = planner.Plan(request);
    length += result->length;
    iterations += static_cast<double>(result->iterations);
    exact += result->outcome == PlanOutcome::kExact;
  }
  state.counters["path_m"] = length / state.iterations();
  state.counters["plan_iterations"] = iterations / state.iterations();
  state.counters["exact"] = static_cast<double>(exact) / state.iterations();
}
void BM_PlanRrtConnect(benchmark::State& s) {
  Plan(s, PlannerType::kRrtConnect, ValidityBackend::kExact);
}
void BM_PlanRrtConnectFcl(benchmark::State& s) {
  Plan(s, PlannerType::kRrtConnect, ValidityBackend::kFcl);
}
void BM_PlanRrtStar(benchmark::State& s) {
  Plan(s, PlannerType::kRrtStar, ValidityBackend::kExact);
}
BENCHMARK(BM_PlanRrtConnect)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PlanRrtConnectFcl)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PlanRrtStar)->Unit(benchmark::kMicrosecond);

// 32 frozen-protocol episodes of the OMPL policy, 16 envs, one thread.
void Episodes(benchmark::State& state, const char* scenario) {
  auto world = Load(scenario);
  sim::BatchConfig config;
  config.num_envs = 16;
  config.episode.jitter = true;
  config.seed = 1000000;
  const int count = 32;
  PlanStats stats;
  for (auto _ : state) {
    auto env = *sim::LocalBatchedEnv::Create(world, config);
    PlannerPolicy policy(env->spec(), *world);
    benchmark::DoNotOptimize(sim::RunEpisodes(env.get(), &policy, count));
    stats = policy.stats();
  }
  state.SetItemsProcessed(state.iterations() * count);  // episodes/s
  state.counters["plan_us"] = 1e6 * stats.plan_time_s / std::max<int64_t>(1, stats.plans);
  state.counters["ompl_plan_us"] = 1e6 * stats.ompl_time_s / std::max<int64_t>(1, stats.ompl_plans);
  state.counters["ompl_share"] =
      static_cast<double>(stats.ompl_plans) / std::max<int64_t>(1, stats.plans);
  state.counters["max_plan_ms"] = 1e3 * stats.max_plan_time_s;
}
void BM_EpisodesTraining(benchmark::State& s) { Episodes(s, "training"); }
void BM_EpisodesTestA(benchmark::State& s) { Episodes(s, "test-a"); }
BENCHMARK(BM_EpisodesTraining)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_EpisodesTestA)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
}  // namespace auvhunt::planning

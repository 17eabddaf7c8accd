// Hot paths of the geometry module: one hunter's sonar fan (exact and
// octree) and one hunter's collision checks per sub-step.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "common/angles.h"
#include "geometry/scenarios.h"
#include "geometry/world.h"

namespace auvhunt::geometry {
namespace {

std::shared_ptr<const World> TrainingWorld(double resolution) {
  WorldOptions options;
  options.octree_resolution_m = resolution;
  return *World::Build(*LoadScenario("training"), options);
}

// Random valid poses, a fixed set so every back-end sees the same queries.
std::vector<Pose> Poses(const World& world, int n) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> xy(5, 495), z(5, 195), psi(-kPi, kPi);
  std::vector<Pose> poses;
  while (static_cast<int>(poses.size()) < n) {
    Pose p{{xy(rng), xy(rng), z(rng)}, psi(rng)};
    if (!world.PointInObstacle(p.position, 2.0)) poses.push_back(p);
  }
  return poses;
}

void BM_SonarExact(benchmark::State& state) {
  auto world = TrainingWorld(1.0);
  const auto poses = Poses(*world, 1024);
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(world->CastSonar(poses[i++ & 1023], SonarBackend::kExact));
  }
  state.SetLabel("30 rays, training layout");
}
BENCHMARK(BM_SonarExact);

void BM_SonarOctree(benchmark::State& state) {
  auto world = TrainingWorld(state.range(0) / 10.0);
  const auto poses = Poses(*world, 1024);
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(world->CastSonar(poses[i++ & 1023], SonarBackend::kOctree));
  }
  state.SetLabel("30 rays, resolution " + std::to_string(state.range(0) / 10.0) + " m");
}
BENCHMARK(BM_SonarOctree)->Arg(5)->Arg(10);

// Sonar near obstacles, where every zone casts its rays.
void BM_SonarExactNearObstacle(benchmark::State& state) {
  auto world = TrainingWorld(1.0);
  const Pose pose{{100, 200, 50}, 0.0};  // 21.7 m west of W1, facing it
  for (auto _ : state) benchmark::DoNotOptimize(world->CastSonar(pose, SonarBackend::kExact));
}
BENCHMARK(BM_SonarExactNearObstacle);

void BM_SonarOctreeNearObstacle(benchmark::State& state) {
  auto world = TrainingWorld(1.0);
  const Pose pose{{100, 200, 50}, 0.0};
  for (auto _ : state) benchmark::DoNotOptimize(world->CastSonar(pose, SonarBackend::kOctree));
}
BENCHMARK(BM_SonarOctreeNearObstacle);

void BM_CapsuleCollides(benchmark::State& state) {
  auto world = TrainingWorld(1.0);
  const auto poses = Poses(*world, 1024);
  size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(world->CapsuleCollides(poses[i++ & 1023]));
  state.SetLabel("random poses (mostly far from obstacles)");
}
BENCHMARK(BM_CapsuleCollides);

void BM_CapsuleCollidesNearObstacle(benchmark::State& state) {
  auto world = TrainingWorld(1.0);
  const Pose pose{{120.5, 200, 50}, 0.0};  // within capsule reach of W1's AABB test
  for (auto _ : state) benchmark::DoNotOptimize(world->CapsuleCollides(pose));
  state.SetLabel("FCL capsule-box narrow phase");
}
BENCHMARK(BM_CapsuleCollidesNearObstacle);

// A world as episodes use it: exact sonar, so no octree is built.
void BM_BuildTrainingWorld(benchmark::State& state) {
  auto layout = *LoadScenario("training");
  for (auto _ : state) benchmark::DoNotOptimize(World::Build(layout));
}
BENCHMARK(BM_BuildTrainingWorld)->Unit(benchmark::kMicrosecond);

// A world and its octree (built on first use), at a voxel size of arg/10 m.
void BM_BuildTrainingWorldWithOctree(benchmark::State& state) {
  auto layout = *LoadScenario("training");
  WorldOptions options;
  options.octree_resolution_m = state.range(0) / 10.0;
  for (auto _ : state) {
    auto world = World::Build(layout, options);
    benchmark::DoNotOptimize((*world)->octree_leaf_count());
  }
  state.SetLabel("octree surfaces at " + std::to_string(state.range(0) / 10.0) + " m");
}
BENCHMARK(BM_BuildTrainingWorldWithOctree)->Arg(5)->Arg(10)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace auvhunt::geometry

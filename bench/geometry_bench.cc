// Hot paths of the geometry module: one hunter's sonar fan (exact and
// octree) and one hunter's collision checks per sub-step; on large layouts
// (dense fields of 64 to 4096 boxes) the exact loop against the bullet tree
// and FCL's own broadphase (DynamicAABBTreeCollisionManager).
#include <benchmark/benchmark.h>
#include <malloc.h>

#include <random>
#include <vector>

#include "common/angles.h"
#include "fcl/broadphase/broadphase_dynamic_AABB_tree.h"
#include "fcl/broadphase/default_broadphase_callbacks.h"
#include "fcl/geometry/shape/box.h"
#include "fcl/geometry/shape/capsule.h"
#include "geometry/obstacle_field.h"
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

// `training` with arg(0) - 6 boxes of a dense field added: arg(0) obstacles.
Layout LargeLayout(int obstacles) {
  ObstacleFieldConfig field;
  field.count = obstacles - 6;
  return *AddObstacleField(*LoadScenario("training"), field, 11);
}

std::shared_ptr<const World> LargeWorld(int obstacles, SonarBackend backend) {
  WorldOptions options;
  options.sonar_backend = backend;
  options.build_octree = false;
  return *World::Build(LargeLayout(obstacles), options);
}

void SonarLarge(benchmark::State& state, SonarBackend backend) {
  auto world = LargeWorld(static_cast<int>(state.range(0)), backend);
  const auto poses = Poses(*world, 1024);
  size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(world->CastSonar(poses[i++ & 1023]));
  state.SetLabel(std::to_string(state.range(0)) + " obstacles");
}
void BM_SonarLargeExact(benchmark::State& state) { SonarLarge(state, SonarBackend::kExact); }
void BM_SonarLargeBullet(benchmark::State& state) { SonarLarge(state, SonarBackend::kBullet); }
BENCHMARK(BM_SonarLargeExact)->Arg(6)->Arg(16)->Arg(32)->Arg(64)->Arg(256)->Arg(1024)->Arg(4096);
BENCHMARK(BM_SonarLargeBullet)->Arg(6)->Arg(16)->Arg(32)->Arg(64)->Arg(256)->Arg(1024)->Arg(4096);

void CapsuleLarge(benchmark::State& state, SonarBackend backend) {
  auto world = LargeWorld(static_cast<int>(state.range(0)), backend);
  const auto poses = Poses(*world, 1024);
  size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(world->CapsuleCollides(poses[i++ & 1023]));
  state.SetLabel(std::to_string(state.range(0)) + " obstacles");
}
void BM_CapsuleLargeExact(benchmark::State& state) { CapsuleLarge(state, SonarBackend::kExact); }
void BM_CapsuleLargeBullet(benchmark::State& state) { CapsuleLarge(state, SonarBackend::kBullet); }
BENCHMARK(BM_CapsuleLargeExact)->Arg(6)->Arg(16)->Arg(32)->Arg(64)->Arg(256)->Arg(1024)->Arg(4096);
BENCHMARK(BM_CapsuleLargeBullet)->Arg(6)->Arg(16)->Arg(32)->Arg(64)->Arg(256)->Arg(1024)->Arg(4096);

// The same capsule query through FCL's own broadphase: the boxes in a
// DynamicAABBTreeCollisionManager, the capsule collided against it.
void BM_CapsuleLargeFclManager(benchmark::State& state) {
  const Layout layout = LargeLayout(static_cast<int>(state.range(0)));
  auto world = LargeWorld(static_cast<int>(state.range(0)), SonarBackend::kExact);
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> objects;
  fcl::DynamicAABBTreeCollisionManagerd manager;
  for (const auto& o : layout.obstacles) {
    fcl::Transform3d tf = fcl::Transform3d::Identity();
    tf.translation() = o.box.Center();
    objects.push_back(
        std::make_unique<fcl::CollisionObjectd>(std::make_shared<fcl::Boxd>(o.box.Size()), tf));
    manager.registerObject(objects.back().get());
  }
  manager.setup();
  auto capsule = std::make_shared<fcl::Capsuled>(1.0, 2.0);
  const auto poses = Poses(*world, 1024);
  size_t i = 0;
  for (auto _ : state) {
    const Pose& p = poses[i++ & 1023];
    fcl::Transform3d tf = fcl::Transform3d::Identity();
    const Eigen::Vector3d axis(std::cos(p.heading), std::sin(p.heading), 0.0);
    tf.linear() =
        Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), axis).toRotationMatrix();
    tf.translation() = p.position;
    fcl::CollisionObjectd query(capsule, tf);
    fcl::DefaultCollisionData<double> data;
    manager.collide(&query, &data, fcl::DefaultCollisionFunction);
    benchmark::DoNotOptimize(data.result.isCollision());
  }
  state.SetLabel(std::to_string(state.range(0)) + " obstacles");
}
BENCHMARK(BM_CapsuleLargeFclManager)->Arg(6)->Arg(64)->Arg(256)->Arg(1024)->Arg(4096);

// Building the world (boxes, FCL objects, the tree, the sonar grid) of a
// large layout; the counter `heap_bytes` is what one world holds on the heap
// (glibc's mallinfo2, measured once outside the timed loop).
void BM_BuildLargeWorld(benchmark::State& state) {
  const Layout layout = LargeLayout(static_cast<int>(state.range(0)));
  WorldOptions options;
  options.build_octree = false;
  const size_t before = mallinfo2().uordblks;
  {
    auto world = World::Build(layout, options);
    state.counters["heap_bytes"] = static_cast<double>(mallinfo2().uordblks - before);
  }
  for (auto _ : state) benchmark::DoNotOptimize(World::Build(layout, options));
  state.SetLabel(std::to_string(state.range(0)) + " obstacles");
}
BENCHMARK(BM_BuildLargeWorld)
    ->Arg(6)
    ->Arg(64)
    ->Arg(256)
    ->Arg(1024)
    ->Arg(4096)
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace auvhunt::geometry

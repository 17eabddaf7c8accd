// The world registry without gRPC: limits under concurrent creation, the
// hosted world's reset and step rules, kept trajectories, shared geometry.
#include "server/world_registry.h"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>
#include <vector>

#include "geometry/scenarios.h"
#include "sim/local_batched_env.h"

namespace auvhunt::server {
namespace {

geometry::Layout Training() { return *geometry::LoadScenario("training"); }

sim::BatchConfig Batch(int envs) {
  sim::BatchConfig config;
  config.num_envs = envs;
  config.keep_trajectories = 2;
  config.episode.max_steps = 5;
  return config;
}

TEST(WorldRegistryTest, ConcurrentCreatesStayWithinTheLimits) {
  RegistryLimits limits;
  limits.max_worlds = 5;
  limits.max_total_envs = 9;
  WorldRegistry registry(limits);
  std::atomic<int> created{0}, refused{0};
  std::vector<std::thread> clients;
  for (int c = 0; c < 8; ++c) {
    clients.emplace_back([&] {
      auto world = registry.Create(Training(), Batch(2));
      if (world.ok()) {
        ++created;
      } else if (world.status().code() == absl::StatusCode::kResourceExhausted) {
        ++refused;
      }
    });
  }
  for (auto& t : clients) t.join();
  // 9 envs hold four worlds of two; the other four are refused.
  EXPECT_EQ(created.load(), 4);
  EXPECT_EQ(refused.load(), 4);
  EXPECT_EQ(registry.num_worlds(), 4);
}

TEST(WorldRegistryTest, HostedWorldResetAndStepRules) {
  WorldRegistry registry;
  auto hosted = registry.Create(Training(), Batch(2));
  ASSERT_TRUE(hosted.ok()) << hosted.status();
  HostedWorld& world = **hosted;
  EXPECT_EQ(world.config().num_envs, 2);
  EXPECT_EQ(world.spec().num_hunters, 6);
  const std::vector<float> actions(2 * 6 * 3, 0.0f);
  auto ignore = [](const sim::BatchStep&, const std::vector<float>&) {};

  EXPECT_EQ(world.Step(actions, true, ignore).code(), absl::StatusCode::kFailedPrecondition);
  sim::BatchStep step;
  EXPECT_EQ(world.Reset({1}, {}, &step).code(), absl::StatusCode::kFailedPrecondition);
  ASSERT_TRUE(world.Reset({}, {}, &step).ok());
  EXPECT_EQ(step.episode, (std::vector<int64_t>{0, 1}));
  ASSERT_TRUE(world.Reset({1}, {7}, &step).ok());
  EXPECT_EQ(step.episode, (std::vector<int64_t>{0, 7}));

  int reads = 0;
  EXPECT_EQ(
      world.Step({1.0f}, true, [&](const sim::BatchStep&, const std::vector<float>&) { ++reads; })
          .code(),
      absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(reads, 0) << "a refused step is not read";
  for (int t = 0; t < 5; ++t) {
    ASSERT_TRUE(world
                    .Step(actions, true,
                          [&](const sim::BatchStep& s, const std::vector<float>& expert) {
                            ++reads;
                            EXPECT_TRUE(expert.empty()) << "no expert, no actions";
                            EXPECT_EQ(s.observation.size(),
                                      2u * 6 * world.spec().observation_size());
                          })
                    .ok());
  }
  EXPECT_EQ(reads, 5);

  // Both episodes ended at the step limit and are kept, the newest first.
  auto newest = world.Recorded(0);
  ASSERT_TRUE(newest.ok()) << newest.status();
  EXPECT_EQ(newest->summary.episode, 7);
  EXPECT_EQ(newest->summary.steps, 5);
  EXPECT_EQ(world.Recorded(-1).status().code(), absl::StatusCode::kInvalidArgument);
  const absl::Status past = world.Recorded(2).status();
  EXPECT_EQ(past.code(), absl::StatusCode::kNotFound);
  EXPECT_NE(past.message().find("index: 2 finished episodes are kept"), std::string::npos) << past;
}

TEST(WorldRegistryTest, WorldsOfOneLayoutShareTheirGeometry) {
  WorldRegistry registry;
  auto a = registry.Create(Training(), Batch(1));
  auto b = registry.Create(Training(), Batch(1));
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_NE((*a)->id(), (*b)->id());
  EXPECT_EQ((*a)->world(), (*b)->world());
  EXPECT_TRUE(registry.Destroy((*a)->id()).ok());
  EXPECT_EQ(registry.Get((*a)->id()).status().code(), absl::StatusCode::kNotFound);
  EXPECT_TRUE(registry.Get((*b)->id()).ok());
  EXPECT_EQ(registry.ExpireIdle(WorldRegistry::Clock::now() + std::chrono::hours(1)), 1);
  EXPECT_EQ(registry.num_worlds(), 0);
}

// The geometry cache keeps the most recently used layouts within its byte
// limit: 30 layouts of ~100 KB each (long names) through a 1 MB cache leave at
// most 1 MB (plus the newest), the newest cached, the oldest rebuilt.
TEST(WorldRegistryTest, TheGeometryCacheStaysWithinItsByteLimit) {
  RegistryLimits limits;
  limits.geometry_cache_bytes = 1 << 20;
  WorldRegistry registry(limits);
  auto layout_named = [](int i) {
    geometry::Layout layout = Training();
    layout.name = std::string(100000, 'a' + i % 26) + std::to_string(i);
    return layout;
  };
  auto first = registry.SharedWorld(layout_named(0));
  ASSERT_TRUE(first.ok()) << first.status();
  std::shared_ptr<const geometry::World> last;
  for (int i = 1; i < 30; ++i) {
    auto world = registry.SharedWorld(layout_named(i));
    ASSERT_TRUE(world.ok()) << world.status();
    last = *world;
    EXPECT_LE(registry.geometry_cache_bytes(), limits.geometry_cache_bytes + 200000) << i;
  }
  EXPECT_GT(registry.geometry_cache_entries(), 1);
  EXPECT_LT(registry.geometry_cache_entries(), 30);
  EXPECT_EQ(*registry.SharedWorld(layout_named(29)), last);   // still cached
  EXPECT_NE(*registry.SharedWorld(layout_named(0)), *first);  // evicted, built again
  // A world keeps its geometry after the cache lets go of it.
  EXPECT_EQ((*first)->layout().name, layout_named(0).name);
}

// The training layout with `slabs` thin boxes over its whole footprint under
// the vehicles (z < 21 m; every start is deeper than 50 m): a box grid at the
// spacing rule's cells would list each slab in every cell.
geometry::Layout WithFootprintSlabs(int slabs) {
  geometry::Layout layout = Training();
  for (int i = 0; i < slabs; ++i) {
    geometry::ObstacleSpec slab;
    slab.box = geometry::Box{{0, 0, 0.005 * i}, {500, 500, 0.005 * i + 0.001}};
    layout.obstacles.push_back(slab);
  }
  return layout;
}

TEST(WorldRegistryTest, ConcurrentCreatesOfOneLayoutBuildItsGeometryOnce) {
  WorldRegistry registry;
  const geometry::Layout layout = WithFootprintSlabs(4000);
  std::vector<std::shared_ptr<const geometry::World>> worlds(16);
  std::vector<std::thread> clients;
  for (int c = 0; c < 16; ++c) {
    clients.emplace_back([&, c] {
      auto hosted = registry.Create(layout, Batch(1));
      ASSERT_TRUE(hosted.ok()) << hosted.status();
      worlds[c] = (*hosted)->world();
    });
  }
  for (auto& t : clients) t.join();
  EXPECT_EQ(registry.geometry_builds(), 1);
  EXPECT_EQ(registry.num_worlds(), 16);
  for (const auto& world : worlds) EXPECT_EQ(world, worlds[0]);
  // A failed build is not kept: each try builds again, and fails again (an
  // octree of these slabs is over its budget).
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(registry.SharedWorld(layout, geometry::SonarBackend::kOctree).status().code(),
              absl::StatusCode::kResourceExhausted);
  }
  EXPECT_EQ(registry.geometry_builds(), 3);
}

TEST(WorldRegistryTest, DestroyedWorldsGeometryLeavesTheCacheByWhatItHolds) {
  // Each layout's world is counted at its grid, tree, boxes and FCL objects
  // (about 6 MB for 300 full-footprint slabs), not 1 KB a box.
  RegistryLimits limits;
  WorldRegistry probe(limits);
  auto one = probe.SharedWorld(WithFootprintSlabs(300));
  ASSERT_TRUE(one.ok()) << one.status();
  const size_t counted = probe.geometry_cache_bytes();
  EXPECT_GE(counted, (*one)->memory_bytes());
  EXPECT_GT((*one)->memory_bytes(), size_t{300} * 1024 * 10);
  EXPECT_GT((*one)->grid_cells(), 0);

  limits.geometry_cache_bytes = counted * 5 / 2;  // room for two
  WorldRegistry registry(limits);
  std::vector<std::string> ids;
  for (int k = 0; k < 4; ++k) {
    auto hosted = registry.Create(WithFootprintSlabs(300 - k), Batch(1));
    ASSERT_TRUE(hosted.ok()) << hosted.status();
    ids.push_back((*hosted)->id());
  }
  for (const auto& id : ids) EXPECT_TRUE(registry.Destroy(id).ok());
  EXPECT_EQ(registry.geometry_cache_entries(), 2);
  EXPECT_LE(registry.geometry_cache_bytes(), limits.geometry_cache_bytes);
}

TEST(WorldRegistryTest, AWorldNoCallHasNamedExpiresAfterTheUnclaimedTtl) {
  RegistryLimits limits;
  limits.unclaimed_ttl_s = 60;
  WorldRegistry registry(limits);
  auto orphan = registry.Create(Training(), Batch(1));
  auto claimed = registry.Create(Training(), Batch(1));
  ASSERT_TRUE(orphan.ok() && claimed.ok());
  ASSERT_TRUE(registry.Get((*claimed)->id()).ok());
  const auto now = WorldRegistry::Clock::now();
  EXPECT_EQ(registry.ExpireIdle(now + std::chrono::seconds(30)), 0);
  EXPECT_EQ(registry.ExpireIdle(now + std::chrono::seconds(61)), 1);
  EXPECT_EQ(registry.Get((*orphan)->id()).status().code(), absl::StatusCode::kNotFound);
  EXPECT_TRUE(registry.Get((*claimed)->id()).ok());
}

TEST(WorldRegistryTest, RecordingCountsAgainstItsBudget) {
  size_t one_world = 0;
  {
    WorldRegistry probe;
    auto world = probe.Create(Training(), Batch(2));
    ASSERT_TRUE(world.ok()) << world.status();
    one_world = (*world)->recording_bytes();
  }
  ASSERT_GT(one_world, 0u);
  RegistryLimits limits;
  limits.max_recording_bytes = one_world + one_world / 2;
  WorldRegistry registry(limits);
  auto first = registry.Create(Training(), Batch(2));
  ASSERT_TRUE(first.ok()) << first.status();
  auto second = registry.Create(Training(), Batch(2));
  ASSERT_EQ(second.status().code(), absl::StatusCode::kResourceExhausted);
  EXPECT_NE(second.status().message().find("config.keep_trajectories"), std::string::npos)
      << second.status();
  // A world that records nothing is not counted; a freed budget is reused.
  sim::BatchConfig silent = Batch(2);
  silent.keep_trajectories = 0;
  auto quiet = registry.Create(Training(), silent);
  ASSERT_TRUE(quiet.ok()) << quiet.status();
  EXPECT_EQ((*quiet)->recording_bytes(), 0u);
  ASSERT_TRUE(registry.Destroy((*first)->id()).ok());
  first->reset();
  EXPECT_TRUE(registry.Create(Training(), Batch(2)).ok());
}

}  // namespace
}  // namespace auvhunt::server

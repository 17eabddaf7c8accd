// The worlds a world server hosts: creation within limits, lookup, idle
// expiry, and one immutable geometry World shared by every hosted world
// built from the same layout. gRPC-free: the service converts and delegates.
#ifndef AUVHUNT_SERVER_WORLD_REGISTRY_H_
#define AUVHUNT_SERVER_WORLD_REGISTRY_H_

#include <chrono>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "absl/status/statusor.h"
#include "geometry/layout.h"
#include "geometry/world.h"
#include "sim/local_batched_env.h"

namespace auvhunt::server {

// Server limits (RESOURCE_EXHAUSTED past them).
struct RegistryLimits {
  int max_worlds = 64;            // hosted worlds at once
  int max_envs_per_world = 1024;  // num_envs of one world
  int max_total_envs = 4096;      // over all worlds
  double idle_ttl_s = 900.0;      // a world unused this long is destroyed
};

// One hosted world: its layout, shared geometry and batch. `mu` guards `env`.
struct HostedWorld {
  std::string id;
  geometry::Layout layout;
  std::shared_ptr<const geometry::World> world;
  sim::BatchConfig config;
  std::mutex mu;
  std::unique_ptr<sim::LocalBatchedEnv> env;  // guarded by mu
  bool was_reset = false;                     // guarded by mu
  sim::BatchStep scratch;                     // guarded by mu; reused by every step
};

class WorldRegistry {
 public:
  using Clock = std::chrono::steady_clock;
  explicit WorldRegistry(const RegistryLimits& limits = {});

  // Hosts a new world. INVALID_ARGUMENT for a bad config, RESOURCE_EXHAUSTED
  // over a limit. Thread-safe.
  absl::StatusOr<std::shared_ptr<HostedWorld>> Create(const geometry::Layout& layout,
                                                      const sim::BatchConfig& config);
  // NOT_FOUND for an unknown (or expired) id; marks the world used.
  absl::StatusOr<std::shared_ptr<HostedWorld>> Get(const std::string& id);
  absl::Status Destroy(const std::string& id);
  // Destroys worlds idle for longer than the TTL at `now`; returns how many.
  int ExpireIdle(Clock::time_point now);
  // The shared geometry of a layout, built once while any world uses it.
  absl::StatusOr<std::shared_ptr<const geometry::World>> SharedWorld(
      const geometry::Layout& layout);

  int num_worlds() const;
  const RegistryLimits& limits() const { return limits_; }

 private:
  struct Entry {
    std::shared_ptr<HostedWorld> world;
    Clock::time_point last_used;
  };
  RegistryLimits limits_;
  mutable std::mutex mu_;
  std::map<std::string, Entry> worlds_;                                   // guarded by mu_
  std::map<std::string, std::weak_ptr<const geometry::World>> geometry_;  // guarded by mu_
  uint64_t next_id_ = 1;                                                  // guarded by mu_
};

}  // namespace auvhunt::server

#endif  // AUVHUNT_SERVER_WORLD_REGISTRY_H_

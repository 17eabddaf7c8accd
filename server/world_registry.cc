#include "server/world_registry.h"

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "common/status_macros.h"

namespace auvhunt::server {

WorldRegistry::WorldRegistry(const RegistryLimits& limits) : limits_(limits) {}

absl::StatusOr<std::shared_ptr<const geometry::World>> WorldRegistry::SharedWorld(
    const geometry::Layout& layout) {
  const std::string key = geometry::LayoutToJson(layout);
  {
    std::lock_guard<std::mutex> lock(mu_);
    auto it = geometry_.find(key);
    if (it != geometry_.end()) {
      if (auto world = it->second.lock()) return world;
    }
  }
  // Build outside the lock (tens of ms); a concurrent build of the same
  // layout keeps whichever lands first.
  ASSIGN_OR_RETURN(std::shared_ptr<const geometry::World> built, geometry::World::Build(layout));
  std::lock_guard<std::mutex> lock(mu_);
  auto& slot = geometry_[key];
  if (auto existing = slot.lock()) return existing;
  slot = built;
  return built;
}

absl::StatusOr<std::shared_ptr<HostedWorld>> WorldRegistry::Create(const geometry::Layout& layout,
                                                                   const sim::BatchConfig& config) {
  RETURN_IF_ERROR(config.Validate());
  if (config.num_envs > limits_.max_envs_per_world) {
    return absl::ResourceExhaustedError(absl::StrCat("config.num_envs: ", config.num_envs,
                                                     " exceeds the server limit of ",
                                                     limits_.max_envs_per_world));
  }
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (static_cast<int>(worlds_.size()) >= limits_.max_worlds) {
      return absl::ResourceExhaustedError(
          absl::StrCat("worlds: the server hosts its limit of ", limits_.max_worlds, " worlds"));
    }
    int total = 0;
    for (const auto& [id, e] : worlds_) total += e.world->config.num_envs;
    if (total + config.num_envs > limits_.max_total_envs) {
      return absl::ResourceExhaustedError(
          absl::StrCat("config.num_envs: ", total, " envs are hosted; ", config.num_envs,
                       " more exceed the server limit of ", limits_.max_total_envs));
    }
  }
  ASSIGN_OR_RETURN(auto world, SharedWorld(layout));
  auto hosted = std::make_shared<HostedWorld>();
  hosted->layout = layout;
  hosted->world = world;
  hosted->config = config;
  ASSIGN_OR_RETURN(hosted->env, sim::LocalBatchedEnv::Create(world, config));
  std::lock_guard<std::mutex> lock(mu_);
  if (static_cast<int>(worlds_.size()) >= limits_.max_worlds) {
    return absl::ResourceExhaustedError(
        absl::StrCat("worlds: the server hosts its limit of ", limits_.max_worlds, " worlds"));
  }
  hosted->id = absl::StrFormat("w%06d", next_id_++);
  worlds_[hosted->id] = Entry{hosted, Clock::now()};
  return hosted;
}

absl::StatusOr<std::shared_ptr<HostedWorld>> WorldRegistry::Get(const std::string& id) {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = worlds_.find(id);
  if (it == worlds_.end()) {
    return absl::NotFoundError(
        absl::StrCat("world_id: no world \"", id, "\" (never created, destroyed, or expired)"));
  }
  it->second.last_used = Clock::now();
  return it->second.world;
}

absl::Status WorldRegistry::Destroy(const std::string& id) {
  std::lock_guard<std::mutex> lock(mu_);
  if (worlds_.erase(id) == 0) {
    return absl::NotFoundError(absl::StrCat("world_id: no world \"", id, "\""));
  }
  return absl::OkStatus();
}

int WorldRegistry::ExpireIdle(Clock::time_point now) {
  std::lock_guard<std::mutex> lock(mu_);
  int removed = 0;
  const auto ttl = std::chrono::duration<double>(limits_.idle_ttl_s);
  for (auto it = worlds_.begin(); it != worlds_.end();) {
    if (now - it->second.last_used > ttl) {
      it = worlds_.erase(it);
      ++removed;
    } else {
      ++it;
    }
  }
  return removed;
}

int WorldRegistry::num_worlds() const {
  std::lock_guard<std::mutex> lock(mu_);
  return static_cast<int>(worlds_.size());
}

}  // namespace auvhunt::server

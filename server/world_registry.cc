#include "server/world_registry.h"

#include <algorithm>
#include <exception>
#include <random>
#include <utility>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "common/short_text.h"
#include "common/status_macros.h"
#include "learner/predictor_slot.h"
#include "sim/local_batched_env.h"

namespace auvhunt::server {

HostedWorld::HostedWorld(std::string id, std::string owner, geometry::Layout layout,
                         std::shared_ptr<const geometry::World> world,
                         const sim::BatchConfig& config, std::unique_ptr<sim::LocalBatchedEnv> env)
    : id_(std::move(id)),
      owner_(std::move(owner)),
      layout_(std::move(layout)),
      world_(std::move(world)),
      config_(config),
      spec_(env->spec()),
      recording_bytes_(env->recording_bytes_bound()),
      env_(std::move(env)) {}

HostedWorld::~HostedWorld() = default;

absl::Status HostedWorld::Reset(const std::vector<int>& envs, const std::vector<int64_t>& numbers,
                                sim::BatchStep* out, std::vector<float>* expert_actions) {
  absl::MutexLock lock(&mu_);
  if (envs.empty()) {
    if (!numbers.empty()) {
      std::vector<int> all(config_.num_envs);
      for (int k = 0; k < config_.num_envs; ++k) all[k] = k;
      RETURN_IF_ERROR(env_->ResetEnvsAs(all, numbers, out));
    } else {
      RETURN_IF_ERROR(env_->Reset(out));
    }
    was_reset_ = true;
  } else if (!was_reset_) {
    return absl::FailedPreconditionError("envs: reset every env once before choosing some");
  } else if (numbers.empty()) {
    RETURN_IF_ERROR(env_->ResetEnvs(envs, out));
  } else {
    RETURN_IF_ERROR(env_->ResetEnvsAs(envs, numbers, out));
  }
  if (slot_ != nullptr) {
    std::vector<int> started = envs;
    if (started.empty()) {
      for (int k = 0; k < config_.num_envs; ++k) started.push_back(k);
    }
    RETURN_IF_ERROR(slot_->Started(started, out));
  }
  if (expert_ != nullptr) {
    expert_->Act(*out, &expert_actions_);
    if (expert_actions != nullptr) *expert_actions = expert_actions_;
  }
  return absl::OkStatus();
}

void HostedWorld::SetExpert(std::unique_ptr<sim::Policy> expert) {
  absl::MutexLock lock(&mu_);
  expert_ = std::move(expert);
}

void HostedWorld::SetPredictorSlot(std::unique_ptr<learner::PredictorSlot> slot) {
  absl::MutexLock lock(&mu_);
  slot_ = std::move(slot);
}

bool HostedWorld::has_expert() const {
  absl::MutexLock lock(&mu_);
  return expert_ != nullptr;
}

absl::Status HostedWorld::Step(const std::vector<float>& actions, bool auto_reset,
                               StepReader read) {
  absl::MutexLock lock(&mu_);
  if (!was_reset_) return absl::FailedPreconditionError("world_id: call Reset before Step");
  if (auto_reset) {
    RETURN_IF_ERROR(env_->Step(actions, &scratch_));
  } else {
    RETURN_IF_ERROR(env_->StepWithoutReset(actions, &scratch_));
  }
  if (slot_ != nullptr) RETURN_IF_ERROR(slot_->Stepped(&scratch_, auto_reset));
  if (expert_ != nullptr) expert_->Act(scratch_, &expert_actions_);
  read(scratch_, expert_actions_);
  return absl::OkStatus();
}

absl::StatusOr<sim::RecordedEpisode> HostedWorld::Recorded(int index) const {
  if (index < 0) return absl::InvalidArgumentError("index: must be >= 0");
  absl::MutexLock lock(&mu_);
  const auto& recorded = env_->recorded();
  if (index >= static_cast<int>(recorded.size())) {
    return absl::NotFoundError(absl::StrCat("index: ", recorded.size(),
                                            " finished episodes are kept, asked for #", index));
  }
  return recorded[recorded.size() - 1 - index];
}

WorldRegistry::WorldRegistry(const RegistryLimits& limits) : limits_(limits) {}

absl::StatusOr<std::shared_ptr<const geometry::World>> WorldRegistry::SharedWorld(
    const geometry::Layout& layout, geometry::SonarBackend backend) {
  const std::string key =
      absl::StrCat(geometry::SonarBackendName(backend), "\n", geometry::LayoutToJson(layout));
  std::shared_ptr<PendingGeometry> pending;
  bool builds_it = false;
  {
    absl::MutexLock lock(&mu_);
    auto it = geometry_.find(key);
    if (it != geometry_.end()) {
      it->second.last_used = ++geometry_tick_;
      return it->second.world;
    }
    auto building = building_.find(key);
    if (building != building_.end()) {
      pending = building->second;
    } else {
      pending = std::make_shared<PendingGeometry>();
      building_.emplace(key, pending);
      ++geometry_builds_;
      builds_it = true;
    }
  }
  if (!builds_it) {
    pending->done.WaitForNotification();
    return pending->result;
  }
  // Build outside the lock (tens of ms; bounded by the octree's and the
  // grid's budgets); callers of the same layout meanwhile wait above.
  geometry::WorldOptions options;
  options.sonar_backend = backend;
  absl::StatusOr<std::shared_ptr<const geometry::World>> built;
  try {
    built = geometry::World::Build(layout, options);
  } catch (const std::exception& e) {  // its waiters must hear of it too
    built = absl::InternalError(absl::StrCat("the world could not be built: ", e.what()));
  }
  if (!built.ok() && absl::StartsWith(built.status().message(), "sonar_backend: ")) {
    built = absl::Status(built.status().code(),
                         absl::StrCat("config.backend: ", built.status().message().substr(15)));
  }
  {
    absl::MutexLock lock(&mu_);
    if (built.ok()) {
      CachedGeometry& slot = geometry_[key];
      slot.world = *built;
      slot.last_used = ++geometry_tick_;
      EvictGeometry();
    }
    building_.erase(key);
  }
  pending->result = built;
  pending->done.Notify();
  return built;
}

namespace {

// What one cached geometry is counted as: its key and what the world holds
// (geometry::World::memory_bytes, never building anything to measure it).
size_t CachedBytes(const std::string& key, const geometry::World& world) {
  return key.size() + world.memory_bytes();
}

}  // namespace

size_t WorldRegistry::GeometryBytes() const {
  size_t total = 0;
  for (const auto& [key, cached] : geometry_) total += CachedBytes(key, *cached.world);
  return total;
}

void WorldRegistry::EvictGeometry() {
  while (geometry_.size() > 1 && GeometryBytes() > limits_.geometry_cache_bytes) {
    auto oldest = geometry_.begin();
    for (auto it = geometry_.begin(); it != geometry_.end(); ++it) {
      if (it->second.last_used < oldest->second.last_used) oldest = it;
    }
    geometry_.erase(oldest);
  }
}

int64_t WorldRegistry::geometry_builds() const {
  absl::MutexLock lock(&mu_);
  return geometry_builds_;
}

int WorldRegistry::geometry_cache_entries() const {
  absl::MutexLock lock(&mu_);
  return static_cast<int>(geometry_.size());
}

size_t WorldRegistry::geometry_cache_bytes() const {
  absl::MutexLock lock(&mu_);
  return GeometryBytes();
}

absl::Status WorldRegistry::CheckRoomFor(int num_envs, size_t recording_bytes,
                                         const std::string& owner) const {
  if (static_cast<int>(worlds_.size()) >= limits_.max_worlds) {
    return absl::ResourceExhaustedError(
        absl::StrCat("worlds: the server hosts its limit of ", limits_.max_worlds, " worlds"));
  }
  int total = 0, owned_worlds = 0, owned_envs = 0;
  size_t recording = 0;
  for (const auto& [id, e] : worlds_) {
    total += e.world->config().num_envs;
    recording += e.world->recording_bytes();
    if (e.world->owner() == owner) {
      ++owned_worlds;
      owned_envs += e.world->config().num_envs;
    }
  }
  // Whose quota it is: a token's, or that of every caller without one.
  const char* whose =
      owner.empty() ? "the callers without a token (who share one quota)" : "this caller's token";
  if (limits_.max_worlds_per_owner > 0 && owned_worlds >= limits_.max_worlds_per_owner) {
    return absl::ResourceExhaustedError(
        absl::StrCat("worlds: ", whose, " holds its quota of ", limits_.max_worlds_per_owner,
                     " worlds (--max-worlds-per-token); destroy one first"));
  }
  if (limits_.max_envs_per_owner > 0 && owned_envs + num_envs > limits_.max_envs_per_owner) {
    return absl::ResourceExhaustedError(absl::StrCat(
        "config.num_envs: ", whose, " holds ", owned_envs, " envs; ", num_envs,
        " more exceed its quota of ", limits_.max_envs_per_owner, " (--max-envs-per-token)"));
  }
  if (total + num_envs > limits_.max_total_envs) {
    return absl::ResourceExhaustedError(
        absl::StrCat("config.num_envs: ", total, " envs are hosted; ", num_envs,
                     " more exceed the server limit of ", limits_.max_total_envs));
  }
  if (recording + recording_bytes > limits_.max_recording_bytes) {
    constexpr double kMiB = 1 << 20;
    return absl::ResourceExhaustedError(absl::StrFormat(
        "config.keep_trajectories: recording in this world can hold %.1f MiB, with %.1f MiB "
        "held by other worlds over the server's recording budget of %.1f MiB (record fewer "
        "episodes or envs, or none)",
        recording_bytes / kMiB, recording / kMiB, limits_.max_recording_bytes / kMiB));
  }
  return absl::OkStatus();
}

namespace {

// "w" and 128 bits from the operating system's random source, in hex.
std::string RandomWorldId() {
  std::random_device source;
  std::string id = "w";
  for (int k = 0; k < 4; ++k) absl::StrAppendFormat(&id, "%08x", source());
  return id;
}

}  // namespace

absl::StatusOr<std::shared_ptr<HostedWorld>> WorldRegistry::Create(const geometry::Layout& layout,
                                                                   const sim::BatchConfig& config,
                                                                   const std::string& owner) {
  return Create(std::vector<geometry::Layout>{layout}, config, owner);
}

absl::StatusOr<std::shared_ptr<HostedWorld>> WorldRegistry::Create(
    const std::vector<geometry::Layout>& layouts, const sim::BatchConfig& config,
    const std::string& owner, geometry::SonarBackend backend) {
  if (layouts.empty()) return absl::InvalidArgumentError("layouts: at least one is required");
  RETURN_IF_ERROR(config.Validate());
  if (config.num_envs > limits_.max_envs_per_world) {
    return absl::ResourceExhaustedError(absl::StrCat("config.num_envs: ", config.num_envs,
                                                     " exceeds the server limit of ",
                                                     limits_.max_envs_per_world));
  }
  {
    absl::MutexLock lock(&mu_);
    RETURN_IF_ERROR(CheckRoomFor(config.num_envs, 0, owner));
  }
  // Build outside the lock; the room is checked again before the world is
  // added, since other worlds may have come meanwhile.
  std::vector<std::shared_ptr<const geometry::World>> worlds;
  for (const auto& layout : layouts) {
    ASSIGN_OR_RETURN(std::shared_ptr<const geometry::World> world, SharedWorld(layout, backend));
    worlds.push_back(std::move(world));
  }
  std::shared_ptr<const geometry::World> first = worlds.front();
  ASSIGN_OR_RETURN(std::unique_ptr<sim::LocalBatchedEnv> env,
                   sim::LocalBatchedEnv::Create(std::move(worlds), config));
  absl::MutexLock lock(&mu_);
  RETURN_IF_ERROR(CheckRoomFor(config.num_envs, env->recording_bytes_bound(), owner));
  std::string id = RandomWorldId();
  while (worlds_.count(id) > 0) id = RandomWorldId();
  auto hosted = std::make_shared<HostedWorld>(std::move(id), owner, layouts.front(),
                                              std::move(first), config, std::move(env));
  worlds_[hosted->id()] = Entry{hosted, Clock::now()};
  return hosted;
}

std::map<std::string, WorldRegistry::Entry>::iterator WorldRegistry::FindOwned(
    const std::string& id, const std::string& owner) {
  auto it = worlds_.find(id);
  return it != worlds_.end() && it->second.world->owner() == owner ? it : worlds_.end();
}

absl::StatusOr<std::shared_ptr<HostedWorld>> WorldRegistry::Get(const std::string& id,
                                                                const std::string& owner) {
  absl::MutexLock lock(&mu_);
  auto it = FindOwned(id, owner);
  if (it == worlds_.end()) {
    return absl::NotFoundError(absl::StrCat("world_id: no world \"", ShortText(id),
                                            "\" (never created, destroyed, or expired)"));
  }
  it->second.last_used = Clock::now();
  it->second.claimed = true;
  return it->second.world;
}

absl::Status WorldRegistry::Destroy(const std::string& id, const std::string& owner) {
  absl::MutexLock lock(&mu_);
  auto it = FindOwned(id, owner);
  if (it == worlds_.end()) {
    return absl::NotFoundError(absl::StrCat("world_id: no world \"", ShortText(id), "\""));
  }
  worlds_.erase(it);
  EvictGeometry();
  return absl::OkStatus();
}

int WorldRegistry::ExpireIdle(Clock::time_point now) {
  absl::MutexLock lock(&mu_);
  int removed = 0;
  const auto ttl = std::chrono::duration<double>(limits_.idle_ttl_s);
  const auto unclaimed_ttl =
      std::chrono::duration<double>(std::min(limits_.idle_ttl_s, limits_.unclaimed_ttl_s));
  for (auto it = worlds_.begin(); it != worlds_.end();) {
    if (now - it->second.last_used > (it->second.claimed ? ttl : unclaimed_ttl)) {
      it = worlds_.erase(it);
      ++removed;
    } else {
      ++it;
    }
  }
  if (removed > 0) EvictGeometry();
  return removed;
}

int WorldRegistry::num_worlds() const {
  absl::MutexLock lock(&mu_);
  return static_cast<int>(worlds_.size());
}

}  // namespace auvhunt::server

// The worlds a world server hosts: creation within limits, lookup, idle
// expiry, and one immutable geometry World shared by every hosted world
// built from the same layout. gRPC-free: the service converts and delegates.
#ifndef AUVHUNT_SERVER_WORLD_REGISTRY_H_
#define AUVHUNT_SERVER_WORLD_REGISTRY_H_

#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/functional/function_ref.h"
#include "absl/status/statusor.h"
#include "absl/synchronization/mutex.h"
#include "absl/synchronization/notification.h"
#include "geometry/layout.h"
#include "geometry/world.h"
#include "sim/batched_env.h"
#include "sim/policy.h"

namespace auvhunt::sim {
class LocalBatchedEnv;   // sim/local_batched_env.h
struct RecordedEpisode;  // sim/local_batched_env.h
}  // namespace auvhunt::sim

namespace auvhunt::learner {
class PredictorSlot;  // learner/predictor_slot.h
}  // namespace auvhunt::learner

namespace auvhunt::server {

// Server limits (RESOURCE_EXHAUSTED past them).
struct RegistryLimits {
  int max_worlds = 64;            // hosted worlds at once
  int max_envs_per_world = 1024;  // num_envs of one world
  int max_total_envs = 4096;      // over all worlds
  // Each owner's share (a caller's bearer token; callers of a server without
  // tokens are one owner, "", and share it): worlds and envs at once; 0 = no
  // share of its own, the server's limits only. auvhunt-world sets 16 and
  // 1024 when it has tokens (--max-worlds-per-token, --max-envs-per-token).
  int max_worlds_per_owner = 0;
  int max_envs_per_owner = 0;
  double idle_ttl_s = 900.0;  // a world unused this long is destroyed
  // A world no call has named since CreateWorld made it is destroyed this
  // long after its creation (at most idle_ttl_s): its creator never got the
  // id when the call ended (deadline, cancel) after the server's last check,
  // so it holds a slot for this long at most (--unclaimed-ttl).
  double unclaimed_ttl_s = 60.0;
  // The geometry cache (SharedWorld) keeps the most recently used layouts'
  // worlds up to this many bytes, each counted as its key (the layout text)
  // and geometry::World::memory_bytes() (boxes, FCL objects, bullet tree,
  // box grid, built octree); the newest entry is kept whatever its size.
  size_t geometry_cache_bytes = 256u << 20;
  // Trajectory recording (keep_trajectories > 0) over all worlds, counted
  // at each world's bound (sim::LocalBatchedEnv::recording_bytes_bound).
  size_t max_recording_bytes = size_t{1} << 30;
};

// One hosted world: its id, layout, shared geometry, batch config and spec,
// fixed at creation and read without a lock, and its batch of episodes,
// which every call below steps or reads under the world's own mutex.
// Thread-safe.
class HostedWorld {
 public:
  // `env` must have been created from `world` and `config`; `owner` is the
  // identity of the caller that created it ("" = anyone holding the id).
  HostedWorld(std::string id, std::string owner, geometry::Layout layout,
              std::shared_ptr<const geometry::World> world, const sim::BatchConfig& config,
              std::unique_ptr<sim::LocalBatchedEnv> env);
  ~HostedWorld();
  HostedWorld(const HostedWorld&) = delete;
  HostedWorld& operator=(const HostedWorld&) = delete;

  const std::string& id() const { return id_; }
  const std::string& owner() const { return owner_; }
  const geometry::Layout& layout() const { return layout_; }
  const std::shared_ptr<const geometry::World>& world() const { return world_; }
  const sim::BatchConfig& config() const { return config_; }
  const sim::EnvSpec& spec() const { return spec_; }
  // The most memory the world's trajectory recording can hold (0 = none).
  size_t recording_bytes() const { return recording_bytes_; }

  // Starts episodes into `out`. With `envs` empty: every env, numbered from
  // 0 (or as `numbers`, one per env). Otherwise the chosen envs, with the
  // next numbers (or as `numbers`): FAILED_PRECONDITION before every env was
  // reset once. INVALID_ARGUMENT for a bad index or number (nothing changes).
  // With an expert, `expert_actions` (when not null) gets its actions for
  // the observations in `out`.
  absl::Status Reset(const std::vector<int>& envs, const std::vector<int64_t>& numbers,
                     sim::BatchStep* out, std::vector<float>* expert_actions = nullptr)
      ABSL_LOCKS_EXCLUDED(mu_);

  // Steps every env (same-step auto-reset unless `auto_reset` is false) into
  // the world's reused step and hands that, with the expert's actions for
  // its observations (empty without an expert), to `read` before the lock is
  // released. FAILED_PRECONDITION before the first Reset, INVALID_ARGUMENT
  // for bad actions (nothing changes, `read` is not called).
  using StepReader =
      absl::FunctionRef<void(const sim::BatchStep& step, const std::vector<float>& expert)>;
  absl::Status Step(const std::vector<float>& actions, bool auto_reset, StepReader read)
      ABSL_LOCKS_EXCLUDED(mu_);

  // Attaches `expert` (scripted hunters, which keep a memory of each
  // episode): after every Reset and Step it acts on the world's
  // observations, so its actions label them (a DAgger expert served with
  // the world). Before the first Reset; one expert per world.
  void SetExpert(std::unique_ptr<sim::Policy> expert) ABSL_LOCKS_EXCLUDED(mu_);
  bool has_expert() const ABSL_LOCKS_EXCLUDED(mu_);

  // Attaches the predictor slot (config.predictor,
  // docs/model.md#the-predictor-slot): after every Reset and Step `slot`
  // rewrites each hunter's view of its collaborators with its predictor's
  // estimate, before the expert acts (it labels the observations the world
  // returns, as DAgger labels a run's behind its slot). Before the first
  // Reset; one slot per world.
  void SetPredictorSlot(std::unique_ptr<learner::PredictorSlot> slot) ABSL_LOCKS_EXCLUDED(mu_);

  // A copy of a kept finished episode, 0 = the newest. INVALID_ARGUMENT for
  // a negative index, NOT_FOUND past the kept ones (both name `index`).
  absl::StatusOr<sim::RecordedEpisode> Recorded(int index) const ABSL_LOCKS_EXCLUDED(mu_);

 private:
  const std::string id_;
  const std::string owner_;
  const geometry::Layout layout_;
  const std::shared_ptr<const geometry::World> world_;
  const sim::BatchConfig config_;
  const sim::EnvSpec spec_;
  const size_t recording_bytes_;
  mutable absl::Mutex mu_;
  std::unique_ptr<sim::LocalBatchedEnv> env_ ABSL_GUARDED_BY(mu_);
  bool was_reset_ ABSL_GUARDED_BY(mu_) = false;
  sim::BatchStep scratch_ ABSL_GUARDED_BY(mu_);  // reused by every step
  std::unique_ptr<sim::Policy> expert_ ABSL_GUARDED_BY(mu_);
  std::vector<float> expert_actions_ ABSL_GUARDED_BY(mu_);  // [N][H][3] for the last step
  std::unique_ptr<learner::PredictorSlot> slot_ ABSL_GUARDED_BY(mu_);
};

class WorldRegistry {
 public:
  using Clock = std::chrono::steady_clock;
  explicit WorldRegistry(const RegistryLimits& limits = {});

  // Every call below is thread-safe. A world belongs to the `owner` that
  // created it (a caller's identity, e.g. its bearer token; "" when callers
  // have none): to any other owner it does not exist (NOT_FOUND). Ids are
  // "w" and 32 hex digits, 128 random bits, so one cannot be guessed.
  //
  // Hosts a new world. INVALID_ARGUMENT for a bad config, RESOURCE_EXHAUSTED
  // over a limit.
  absl::StatusOr<std::shared_ptr<HostedWorld>> Create(const geometry::Layout& layout,
                                                      const sim::BatchConfig& config,
                                                      const std::string& owner = "")
      ABSL_LOCKS_EXCLUDED(mu_);
  // `backend` is the worlds' sonar and collision back-end.
  // Hosts a world over a set of layouts (sim::LocalBatchedEnv's episode e on
  // layout (e + config.layout_offset) mod count); its layout() is the first.
  absl::StatusOr<std::shared_ptr<HostedWorld>> Create(
      const std::vector<geometry::Layout>& layouts, const sim::BatchConfig& config,
      const std::string& owner = "", geometry::SonarBackend backend = geometry::SonarBackend::kAuto)
      ABSL_LOCKS_EXCLUDED(mu_);
  // NOT_FOUND for an unknown (or expired) id or another owner's world; marks
  // the world used and claimed (its creator knows the id: from now on only
  // idle_ttl_s expires it).
  absl::StatusOr<std::shared_ptr<HostedWorld>> Get(const std::string& id,
                                                   const std::string& owner = "")
      ABSL_LOCKS_EXCLUDED(mu_);
  // NOT_FOUND as Get. A caller still holding the world keeps it alive until
  // it lets go.
  absl::Status Destroy(const std::string& id, const std::string& owner = "")
      ABSL_LOCKS_EXCLUDED(mu_);
  // Destroys worlds idle for longer than the TTL at `now`, and unclaimed
  // ones older than limits().unclaimed_ttl_s; returns how many.
  int ExpireIdle(Clock::time_point now) ABSL_LOCKS_EXCLUDED(mu_);
  // The shared geometry of a layout: built once and kept in a cache of the
  // most recently used layouts within limits().geometry_cache_bytes (a world
  // holds its geometry whether or not the cache still does), one per
  // layout and back-end. Callers asking for a layout while it is being
  // built wait for that build (one build per layout at a time); a failed
  // build is not kept, and each of its waiters gets its error.
  absl::StatusOr<std::shared_ptr<const geometry::World>> SharedWorld(
      const geometry::Layout& layout,
      geometry::SonarBackend backend = geometry::SonarBackend::kAuto) ABSL_LOCKS_EXCLUDED(mu_);

  int num_worlds() const ABSL_LOCKS_EXCLUDED(mu_);
  // The geometry cache's layouts and their bytes as counted against the limit.
  int geometry_cache_entries() const ABSL_LOCKS_EXCLUDED(mu_);
  size_t geometry_cache_bytes() const ABSL_LOCKS_EXCLUDED(mu_);
  // How many geometry builds SharedWorld (and so Create) has started.
  int64_t geometry_builds() const ABSL_LOCKS_EXCLUDED(mu_);
  const RegistryLimits& limits() const { return limits_; }

 private:
  struct Entry {
    std::shared_ptr<HostedWorld> world;
    Clock::time_point last_used;  // creation, then each Get
    bool claimed = false;         // a Get has named it
  };
  struct CachedGeometry {
    std::shared_ptr<const geometry::World> world;
    uint64_t last_used = 0;  // geometry_tick_ at the last lookup
  };
  // A build in progress, which callers of the same layout wait for.
  struct PendingGeometry {
    absl::Notification done;
    absl::StatusOr<std::shared_ptr<const geometry::World>> result;  // set before done
  };
  // Drops the least recently used geometry until the cache fits its limit,
  // keeping the newest entry.
  void EvictGeometry() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  size_t GeometryBytes() const ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  // The entry of world `id` if `owner` owns it, else worlds_.end().
  std::map<std::string, Entry>::iterator FindOwned(const std::string& id, const std::string& owner)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  // RESOURCE_EXHAUSTED when one more world of `num_envs` envs recording up
  // to `recording_bytes` for `owner` is over a limit, the owner's or the
  // server's.
  absl::Status CheckRoomFor(int num_envs, size_t recording_bytes, const std::string& owner) const
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);

  const RegistryLimits limits_;
  mutable absl::Mutex mu_;
  std::map<std::string, Entry> worlds_ ABSL_GUARDED_BY(mu_);
  std::map<std::string, CachedGeometry> geometry_ ABSL_GUARDED_BY(mu_);  // by layout JSON
  uint64_t geometry_tick_ ABSL_GUARDED_BY(mu_) = 0;
  std::map<std::string, std::shared_ptr<PendingGeometry>> building_ ABSL_GUARDED_BY(mu_);
  int64_t geometry_builds_ ABSL_GUARDED_BY(mu_) = 0;
};

}  // namespace auvhunt::server

#endif  // AUVHUNT_SERVER_WORLD_REGISTRY_H_

// The batched-environment interface over gRPC: worlds hosted by one or
// several auvhunt-world servers, envs spread across them, stepped exactly
// like a LocalBatchedEnv (same seeds ⇒ the same episodes). A server that
// restarts is reconnected with backoff and its world rebuilt; one that stays
// away fails the call with a clear message instead of hanging.
#ifndef AUVHUNT_REMOTE_REMOTE_BATCHED_ENV_H_
#define AUVHUNT_REMOTE_REMOTE_BATCHED_ENV_H_

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "geometry/layout.h"
#include "proto/security.h"
#include "sim/batched_env.h"

namespace auvhunt::remote {

struct RemoteConfig {
  std::vector<std::string> servers;  // host:port, at least one
  std::string scenario;              // a shipped scenario name, or
  std::string layout_json;           // an inline layout
  sim::BatchConfig batch;            // num_envs is the total over all servers
  bool streaming = false;            // step through StepStream instead of unary Step
  double rpc_timeout_s = 60.0;       // deadline of each call
  double connect_timeout_s = 10.0;   // how long a server not (yet) answering is waited for at start
  double reconnect_timeout_s = 20.0;  // how long a vanished server is waited for
  int keep_trajectories = 0;          // finished episodes each server keeps (0 = no recording)
  wire::ClientSecurity security;      // TLS and bearer token (default: plaintext, none)
  std::string backend;                // the worlds' back-end ("" = the server's auto)
  // Told, one line each, when a server is lost and when it is back (its
  // world rebuilt) or given up on; null = silent. `train` prints them.
  std::function<void(const std::string&)> on_reconnect;
};

class RemoteBatchedEnv : public sim::BatchedEnv {
 public:
  // Connects, creates one world per server and reads the spec. Errors are the
  // servers' (INVALID_ARGUMENT naming the field, RESOURCE_EXHAUSTED, ...) or
  // UNAVAILABLE naming the server.
  static absl::StatusOr<std::unique_ptr<RemoteBatchedEnv>> Create(const RemoteConfig& config);
  ~RemoteBatchedEnv() override;  // destroys the worlds (best effort)

  const sim::EnvSpec& spec() const override { return spec_; }
  int num_envs() const override { return config_.batch.num_envs; }
  absl::Status Reset(sim::BatchStep* out) override;
  absl::Status ResetEnvs(const std::vector<int>& envs, sim::BatchStep* out) override;
  absl::Status Step(const std::vector<float>& actions, sim::BatchStep* out) override;

  // The layout the worlds were built from (with its defaults filled in).
  const geometry::Layout& layout() const { return layout_; }
  // The trajectory JSON of a finished episode still kept by its server.
  absl::StatusOr<std::string> FetchTrajectory(int64_t episode);
  // How many times a server's world had to be rebuilt.
  int recoveries() const { return recoveries_; }

 private:
  struct Shard;
  explicit RemoteBatchedEnv(const RemoteConfig& config);
  absl::Status Connect(Shard* shard);
  absl::Status CreateShardWorld(Shard* shard);
  absl::Status Recover(Shard* shard, const absl::Status& cause);
  absl::Status ResetShard(Shard* shard, const std::vector<int>& local_envs,
                          const std::vector<int64_t>& numbers, sim::BatchStep* out);
  absl::Status StepShard(Shard* shard, const std::vector<float>& actions, sim::BatchStep* out);
  void Merge(const Shard& shard, const sim::BatchStep& part, sim::BatchStep* out) const;
  void PrepareOutput(sim::BatchStep* out) const;
  // Keeps what ResetEnvs repeats for envs it leaves running.
  void Remember(const sim::BatchStep& step);

  RemoteConfig config_;
  geometry::Layout layout_;
  sim::EnvSpec spec_;
  std::vector<std::unique_ptr<Shard>> shards_;
  std::vector<int64_t> episode_numbers_;  // episode running in each env
  int64_t next_episode_ = 0;
  std::vector<sim::BatchStep> parts_;  // per-server replies, reused
  sim::BatchStep last_;                // the last output, for envs a ResetEnvs leaves running
  int recoveries_ = 0;
};

// Splits "a:1,b:2" into addresses.
std::vector<std::string> SplitServers(const std::string& list);

}  // namespace auvhunt::remote

#endif  // AUVHUNT_REMOTE_REMOTE_BATCHED_ENV_H_

// The ranks of a data-parallel training run (docs/distributed.md): W
// processes that meet through a rendezvous store and then all-reduce over
// torch's c10d Gloo process group. Torch-free interface; libtorch lives in
// collective.cc, and the tensor operations MappoAgent needs in
// collective_torch.h.
#ifndef AUVHUNT_LEARNER_COLLECTIVE_H_
#define AUVHUNT_LEARNER_COLLECTIVE_H_

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "proto/security.h"

namespace auvhunt::learner {

// Where and how the ranks of one run meet. Plain data with documented
// defaults; Validate() before use.
struct CollectiveConfig {
  int rank = 0;        // this process, in [0, world_size)
  int world_size = 1;  // W, in [1, 64]
  // "file:PATH": a c10d::FileStore at PATH (ranks on one machine);
  // "HOST:PORT": the gRPC rendezvous store (docs/distributed.md#rendezvous),
  // served by rank 0 on that address and reached there by the others.
  std::string rendezvous;
  // With the gRPC store: rank 0 serves it with these (TLS files, accepted
  // tokens, --insecure), every rank calls it with `client` (its token).
  wire::ServerSecurity server;
  wire::ClientSecurity client;
  // The address Gloo's data connections bind and announce: loopback unless
  // told otherwise (a non-loopback one needs `server.insecure`: Gloo's
  // traffic is not encrypted).
  std::string gloo_host = "127.0.0.1";
  double store_timeout_s = 300.0;  // a rendezvous or store wait
  double op_timeout_s = 1800.0;    // one Gloo operation
  // Polled while waiting for the other ranks: true = give up (a stop signal).
  std::function<bool()> cancelled;
  // INVALID_ARGUMENT naming the field (as its train flag).
  absl::Status Validate() const;
};

class Collective {
 public:
  // Joins the run's rendezvous (rank 0 first serves the gRPC store) and
  // connects every pair of ranks. DEADLINE_EXCEEDED naming the rendezvous
  // when the others do not come within store_timeout_s; UNAUTHENTICATED when
  // the gRPC store refuses this rank's token.
  static absl::StatusOr<std::unique_ptr<Collective>> Join(const CollectiveConfig& config);
  // A single process (W = 1): every operation returns its input.
  static std::unique_ptr<Collective> Alone();
  ~Collective();
  Collective(const Collective&) = delete;
  Collective& operator=(const Collective&) = delete;

  int rank() const { return rank_; }
  int world_size() const { return world_size_; }
  bool distributed() const { return world_size_ > 1; }

  // Elementwise sums / maxima over the ranks, in place.
  absl::Status AllReduceSum(std::vector<double>* values);
  absl::Status AllReduceSum(float* data, int64_t n);
  absl::Status AllReduceMax(std::vector<int64_t>* values);
  // Every rank's `mine`, in rank order (sizes may differ).
  absl::StatusOr<std::vector<std::string>> AllGather(const std::string& mine);
  // Rank 0's `text` on every rank.
  absl::Status Broadcast(std::string* text);
  // Rank 0's `n` floats at `data` on every rank.
  absl::Status Broadcast(float* data, int64_t n);
  // `failure` with the ranks that stopped named first: every rank beats a
  // heartbeat into the store every 2 s, and the ranks whose heartbeat
  // stands still for 4.5 s are the ones named.
  absl::Status NameStoppedRanks(const absl::Status& failure);

  struct Impl;  // the c10d objects

 private:
  Collective(int rank, int world_size, std::unique_ptr<Impl> impl);
  int rank_, world_size_;
  std::unique_ptr<Impl> impl_;
  bool rendezvous_is_grpc_ = false;  // rank 0 serves the store
};

}  // namespace auvhunt::learner

#endif  // AUVHUNT_LEARNER_COLLECTIVE_H_

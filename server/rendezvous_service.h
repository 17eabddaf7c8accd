// The gRPC rendezvous store of a data-parallel training run
// (docs/distributed.md#rendezvous): a key-value store with blocking reads
// and counters, what c10d's ranks need to find each other, behind the
// services' TLS and bearer tokens. Rank 0 of a run serves it in-process.
// Torch-free.
#ifndef AUVHUNT_SERVER_RENDEZVOUS_SERVICE_H_
#define AUVHUNT_SERVER_RENDEZVOUS_SERVICE_H_

#include <grpcpp/grpcpp.h>

#include <map>
#include <memory>
#include <string>

#include "absl/base/thread_annotations.h"
#include "absl/status/statusor.h"
#include "absl/synchronization/mutex.h"
#include "auvhunt/v1/rendezvous.grpc.pb.h"
#include "proto/credentials.h"
#include "proto/security.h"

namespace auvhunt::server {

// Limits of one store: keys, bytes per value, and a wait's length.
inline constexpr int kMaxStoreKeys = 100000;
inline constexpr int kMaxStoreKeyBytes = 1024;
inline constexpr int64_t kMaxStoreValueBytes = int64_t{16} << 20;
inline constexpr int64_t kMaxStoreWaitMs = 3600000;
inline constexpr int64_t kMaxStoreTotalBytes = int64_t{256} << 20;  // all values together
inline constexpr int kMaxStoreThreads = 256;                        // calls served at once

// The service. Every call is checked against `tokens` first (UNAUTHENTICATED
// naming `authorization`); requests are validated (INVALID_ARGUMENT naming
// the field, RESOURCE_EXHAUSTED past kMaxStoreKeys).
class RendezvousService final : public v1::RendezvousStore::Service {
 public:
  explicit RendezvousService(wire::TokenCheck tokens) : tokens_(std::move(tokens)) {}

  grpc::Status Set(grpc::ServerContext* context, const v1::StoreSetRequest* request,
                   v1::StoreSetResponse* response) override;
  grpc::Status Get(grpc::ServerContext* context, const v1::StoreGetRequest* request,
                   v1::StoreGetResponse* response) override;
  grpc::Status Add(grpc::ServerContext* context, const v1::StoreAddRequest* request,
                   v1::StoreAddResponse* response) override;
  grpc::Status Check(grpc::ServerContext* context, const v1::StoreCheckRequest* request,
                     v1::StoreCheckResponse* response) override;
  grpc::Status Wait(grpc::ServerContext* context, const v1::StoreWaitRequest* request,
                    v1::StoreWaitResponse* response) override;
  grpc::Status Delete(grpc::ServerContext* context, const v1::StoreDeleteRequest* request,
                      v1::StoreDeleteResponse* response) override;
  grpc::Status NumKeys(grpc::ServerContext* context, const v1::StoreNumKeysRequest* request,
                       v1::StoreNumKeysResponse* response) override;

 private:
  // Blocks until every key is set, the deadline passes (DEADLINE_EXCEEDED
  // naming the first missing key) or the call is cancelled.
  absl::Status AwaitKeys(const google::protobuf::RepeatedPtrField<std::string>& keys,
                         int64_t timeout_ms, grpc::ServerContext* context)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);

  const wire::TokenCheck tokens_;
  absl::Mutex mu_;
  std::map<std::string, std::string> values_ ABSL_GUARDED_BY(mu_);
  int64_t bytes_ ABSL_GUARDED_BY(mu_) = 0;  // of all values
};

// A rendezvous store serving on its own gRPC server until destroyed.
class RendezvousServer {
 public:
  // Serves on `listen` (HOST:PORT, port 0 = any free one) with `security`'s
  // credentials and tokens; INVALID_ARGUMENT naming the flag for bad
  // security files, UNAVAILABLE naming `listen` when the port is taken.
  static absl::StatusOr<std::unique_ptr<RendezvousServer>> Start(
      const std::string& listen, const wire::ServerSecurity& security);
  ~RendezvousServer();
  // The port it listens on.
  int port() const { return port_; }

 private:
  RendezvousServer() = default;
  std::unique_ptr<RendezvousService> service_;
  std::unique_ptr<grpc::Server> server_;
  int port_ = 0;
};

}  // namespace auvhunt::server

#endif  // AUVHUNT_SERVER_RENDEZVOUS_SERVICE_H_

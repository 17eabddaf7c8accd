// A client of the gRPC rendezvous store (server/rendezvous_service.h,
// docs/distributed.md#rendezvous): the calls a c10d::Store makes, with
// absl::Status errors that name the store's address. Torch-free.
#ifndef AUVHUNT_REMOTE_RENDEZVOUS_CLIENT_H_
#define AUVHUNT_REMOTE_RENDEZVOUS_CLIENT_H_

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "proto/security.h"

namespace auvhunt::remote {

class RendezvousClient {
 public:
  // A channel to the store at `address` with `security` (its token sent on
  // every call). Every call waits for the store to come up (rank 0 may start
  // after the others) for up to `connect_ms` more than its own wait.
  // INVALID_ARGUMENT naming the field for unreadable files.
  static absl::StatusOr<std::unique_ptr<RendezvousClient>> Connect(
      const std::string& address, const wire::ClientSecurity& security, int64_t connect_ms);
  ~RendezvousClient();

  absl::Status Set(const std::string& key, const std::string& value);
  // The key's value, once it is set (DEADLINE_EXCEEDED after `timeout_ms`).
  absl::StatusOr<std::string> Get(const std::string& key, int64_t timeout_ms);
  // The key's number after adding `amount` (a missing key counts as 0).
  absl::StatusOr<int64_t> Add(const std::string& key, int64_t amount);
  absl::StatusOr<bool> Check(const std::vector<std::string>& keys);
  absl::Status Wait(const std::vector<std::string>& keys, int64_t timeout_ms);
  absl::StatusOr<bool> Delete(const std::string& key);
  absl::StatusOr<int64_t> NumKeys();

 private:
  struct Impl;
  explicit RendezvousClient(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace auvhunt::remote

#endif  // AUVHUNT_REMOTE_RENDEZVOUS_CLIENT_H_

#include "server/rendezvous_service.h"

#include <algorithm>
#include <chrono>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/time/time.h"
#include "server/guarded_call.h"

namespace auvhunt::server {
namespace {

absl::Status CheckKey(const std::string& key, const std::string& field) {
  if (key.empty() || key.size() > static_cast<size_t>(kMaxStoreKeyBytes)) {
    return absl::InvalidArgumentError(
        absl::StrCat(field, ": must be 1 to ", kMaxStoreKeyBytes, " bytes"));
  }
  return absl::OkStatus();
}

absl::Status CheckKeys(const google::protobuf::RepeatedPtrField<std::string>& keys) {
  if (keys.size() > kMaxStoreKeys) {
    return absl::InvalidArgumentError(absl::StrCat("keys: at most ", kMaxStoreKeys));
  }
  for (int i = 0; i < keys.size(); ++i) {
    RETURN_IF_ERROR(CheckKey(keys[i], absl::StrCat("keys[", i, "]")));
  }
  return absl::OkStatus();
}

absl::Status CheckTimeout(int64_t timeout_ms) {
  if (timeout_ms < 0 || timeout_ms > kMaxStoreWaitMs) {
    return absl::InvalidArgumentError(
        absl::StrCat("timeout_ms: must be in [0, ", kMaxStoreWaitMs, "]"));
  }
  return absl::OkStatus();
}

}  // namespace

absl::Status RendezvousService::AwaitKeys(
    const google::protobuf::RepeatedPtrField<std::string>& keys, int64_t timeout_ms,
    grpc::ServerContext* context) {
  auto all_set = [&]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) {
    return std::all_of(keys.begin(), keys.end(),
                       [&](const std::string& k) { return values_.count(k) > 0; });
  };
  const absl::Time deadline = absl::Now() + absl::Milliseconds(timeout_ms);
  while (!all_set()) {
    const absl::Duration left = deadline - absl::Now();
    if (left <= absl::ZeroDuration()) {
      for (const auto& k : keys) {
        if (values_.count(k) == 0) {
          return absl::DeadlineExceededError(
              absl::StrCat("key \"", k, "\" was not set within ", timeout_ms, " ms"));
        }
      }
    }
    if (context->IsCancelled()) return absl::CancelledError("the call was cancelled");
    // Wakes on every change, and at least every 100 ms to see a cancel.
    mu_.AwaitWithTimeout(absl::Condition(&all_set), std::min(left, absl::Milliseconds(100)));
  }
  return absl::OkStatus();
}

grpc::Status RendezvousService::Set(grpc::ServerContext* context,
                                    const v1::StoreSetRequest* request, v1::StoreSetResponse*) {
  return GuardedCall("Set", tokens_, *context, [&](const std::string&) -> absl::Status {
    RETURN_IF_ERROR(CheckKey(request->key(), "key"));
    if (static_cast<int64_t>(request->value().size()) > kMaxStoreValueBytes) {
      return absl::InvalidArgumentError(
          absl::StrCat("value: at most ", kMaxStoreValueBytes, " bytes"));
    }
    absl::MutexLock lock(&mu_);
    auto it = values_.find(request->key());
    if (it == values_.end() && values_.size() >= kMaxStoreKeys) {
      return absl::ResourceExhaustedError(
          absl::StrCat("key: the store holds its limit of ", kMaxStoreKeys, " keys"));
    }
    const int64_t after = bytes_ - (it == values_.end() ? 0 : it->second.size()) +
                          static_cast<int64_t>(request->value().size());
    if (after > kMaxStoreTotalBytes) {
      return absl::ResourceExhaustedError(
          absl::StrCat("value: the store holds its limit of ", kMaxStoreTotalBytes, " bytes"));
    }
    bytes_ = after;
    values_[request->key()] = request->value();
    return absl::OkStatus();
  });
}

grpc::Status RendezvousService::Get(grpc::ServerContext* context,
                                    const v1::StoreGetRequest* request,
                                    v1::StoreGetResponse* response) {
  return GuardedCall("Get", tokens_, *context, [&](const std::string&) -> absl::Status {
    RETURN_IF_ERROR(CheckKey(request->key(), "key"));
    RETURN_IF_ERROR(CheckTimeout(request->timeout_ms()));
    absl::MutexLock lock(&mu_);
    google::protobuf::RepeatedPtrField<std::string> keys;
    keys.Add()->assign(request->key());
    RETURN_IF_ERROR(AwaitKeys(keys, request->timeout_ms(), context));
    response->set_value(values_[request->key()]);
    return absl::OkStatus();
  });
}

grpc::Status RendezvousService::Add(grpc::ServerContext* context,
                                    const v1::StoreAddRequest* request,
                                    v1::StoreAddResponse* response) {
  return GuardedCall("Add", tokens_, *context, [&](const std::string&) -> absl::Status {
    RETURN_IF_ERROR(CheckKey(request->key(), "key"));
    absl::MutexLock lock(&mu_);
    int64_t value = 0;
    auto it = values_.find(request->key());
    if (it != values_.end() && !absl::SimpleAtoi(it->second, &value)) {
      return absl::InvalidArgumentError(
          absl::StrCat("key: \"", request->key(), "\" holds something other than a number"));
    }
    if (it == values_.end() && values_.size() >= kMaxStoreKeys) {
      return absl::ResourceExhaustedError(
          absl::StrCat("key: the store holds its limit of ", kMaxStoreKeys, " keys"));
    }
    if (__builtin_add_overflow(value, request->amount(), &value)) {
      return absl::InvalidArgumentError("amount: the sum leaves the 64-bit range");
    }
    values_[request->key()] = absl::StrCat(value);
    response->set_value(value);
    return absl::OkStatus();
  });
}

grpc::Status RendezvousService::Check(grpc::ServerContext* context,
                                      const v1::StoreCheckRequest* request,
                                      v1::StoreCheckResponse* response) {
  return GuardedCall("Check", tokens_, *context, [&](const std::string&) -> absl::Status {
    RETURN_IF_ERROR(CheckKeys(request->keys()));
    absl::MutexLock lock(&mu_);
    response->set_all_set(std::all_of(request->keys().begin(), request->keys().end(),
                                      [&](const std::string& k) { return values_.count(k) > 0; }));
    return absl::OkStatus();
  });
}

grpc::Status RendezvousService::Wait(grpc::ServerContext* context,
                                     const v1::StoreWaitRequest* request, v1::StoreWaitResponse*) {
  return GuardedCall("Wait", tokens_, *context, [&](const std::string&) -> absl::Status {
    RETURN_IF_ERROR(CheckKeys(request->keys()));
    RETURN_IF_ERROR(CheckTimeout(request->timeout_ms()));
    absl::MutexLock lock(&mu_);
    return AwaitKeys(request->keys(), request->timeout_ms(), context);
  });
}

grpc::Status RendezvousService::Delete(grpc::ServerContext* context,
                                       const v1::StoreDeleteRequest* request,
                                       v1::StoreDeleteResponse* response) {
  return GuardedCall("Delete", tokens_, *context, [&](const std::string&) -> absl::Status {
    RETURN_IF_ERROR(CheckKey(request->key(), "key"));
    absl::MutexLock lock(&mu_);
    auto it = values_.find(request->key());
    response->set_deleted(it != values_.end());
    if (it != values_.end()) {
      bytes_ -= static_cast<int64_t>(it->second.size());
      values_.erase(it);
    }
    return absl::OkStatus();
  });
}

grpc::Status RendezvousService::NumKeys(grpc::ServerContext* context,
                                        const v1::StoreNumKeysRequest*,
                                        v1::StoreNumKeysResponse* response) {
  return GuardedCall("NumKeys", tokens_, *context, [&](const std::string&) -> absl::Status {
    absl::MutexLock lock(&mu_);
    response->set_num_keys(static_cast<int64_t>(values_.size()));
    return absl::OkStatus();
  });
}

absl::StatusOr<std::unique_ptr<RendezvousServer>> RendezvousServer::Start(
    const std::string& listen, const wire::ServerSecurity& security) {
  ASSIGN_OR_RETURN(auto credentials, wire::MakeServerCredentials(security, listen));
  wire::TokenCheck tokens;
  if (!security.auth_token_file.empty()) {
    ASSIGN_OR_RETURN(auto accepted, wire::ReadServerTokens(security.auth_token_file));
    tokens = wire::TokenCheck(std::move(accepted));
  }
  std::unique_ptr<RendezvousServer> server(new RendezvousServer());
  server->service_ = std::make_unique<RendezvousService>(std::move(tokens));
  grpc::ServerBuilder builder;
  builder.AddListeningPort(listen, credentials, &server->port_);
  builder.RegisterService(server->service_.get());
  builder.SetMaxReceiveMessageSize(static_cast<int>(kMaxStoreValueBytes + (1 << 16)));
  // Every blocked Get or Wait holds a thread: at most this many at once.
  grpc::ResourceQuota quota("rendezvous");
  quota.SetMaxThreads(kMaxStoreThreads);
  builder.SetResourceQuota(quota);
  server->server_ = builder.BuildAndStart();
  if (server->server_ == nullptr || server->port_ == 0) {
    return absl::UnavailableError(
        absl::StrCat("--rendezvous: cannot serve the rendezvous store on ", listen,
                     " (the port is taken, or the address is not this machine's)"));
  }
  return server;
}

RendezvousServer::~RendezvousServer() {
  if (server_) server_->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(1));
}

}  // namespace auvhunt::server

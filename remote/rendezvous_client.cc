#include "remote/rendezvous_client.h"

#include <grpcpp/grpcpp.h>

#include <chrono>

#include "absl/strings/str_cat.h"
#include "auvhunt/v1/rendezvous.grpc.pb.h"
#include "proto/credentials.h"

namespace auvhunt::remote {
namespace {

// A call's failure as a Status naming the store and the operation.
absl::Status FromGrpc(const grpc::Status& s, const std::string& address, const char* op) {
  return absl::Status(
      static_cast<absl::StatusCode>(s.error_code()),
      absl::StrCat("rendezvous store ", address, ": ", op, ": ", s.error_message()));
}

// A deadline past the store's own wait, so that its DEADLINE_EXCEEDED (which
// names the key) arrives first; 30 s for the calls that do not wait.
void SetDeadline(grpc::ClientContext* context, int64_t wait_ms) {
  context->set_deadline(std::chrono::system_clock::now() +
                        std::chrono::milliseconds(wait_ms + 30000));
}

}  // namespace

struct RendezvousClient::Impl {
  std::string address;
  std::unique_ptr<v1::RendezvousStore::Stub> stub;
};

RendezvousClient::RendezvousClient(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
RendezvousClient::~RendezvousClient() = default;

absl::StatusOr<std::unique_ptr<RendezvousClient>> RendezvousClient::Connect(
    const std::string& address, const wire::ClientSecurity& security) {
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(17 << 20);
  args.SetMaxSendMessageSize(17 << 20);
  auto channel = wire::OpenChannel(address, security, args);
  if (!channel.ok()) return channel.status();
  auto impl = std::make_unique<Impl>();
  impl->address = address;
  impl->stub = v1::RendezvousStore::NewStub(*channel);
  return std::unique_ptr<RendezvousClient>(new RendezvousClient(std::move(impl)));
}

absl::Status RendezvousClient::Set(const std::string& key, const std::string& value) {
  grpc::ClientContext context;
  SetDeadline(&context, 0);
  v1::StoreSetRequest request;
  request.set_key(key);
  request.set_value(value);
  v1::StoreSetResponse response;
  const grpc::Status s = impl_->stub->Set(&context, request, &response);
  return s.ok() ? absl::OkStatus() : FromGrpc(s, impl_->address, "Set");
}

absl::StatusOr<std::string> RendezvousClient::Get(const std::string& key, int64_t timeout_ms) {
  grpc::ClientContext context;
  SetDeadline(&context, timeout_ms);
  v1::StoreGetRequest request;
  request.set_key(key);
  request.set_timeout_ms(timeout_ms);
  v1::StoreGetResponse response;
  const grpc::Status s = impl_->stub->Get(&context, request, &response);
  if (!s.ok()) return FromGrpc(s, impl_->address, "Get");
  return response.value();
}

absl::StatusOr<int64_t> RendezvousClient::Add(const std::string& key, int64_t amount) {
  grpc::ClientContext context;
  SetDeadline(&context, 0);
  v1::StoreAddRequest request;
  request.set_key(key);
  request.set_amount(amount);
  v1::StoreAddResponse response;
  const grpc::Status s = impl_->stub->Add(&context, request, &response);
  if (!s.ok()) return FromGrpc(s, impl_->address, "Add");
  return response.value();
}

absl::StatusOr<bool> RendezvousClient::Check(const std::vector<std::string>& keys) {
  grpc::ClientContext context;
  SetDeadline(&context, 0);
  v1::StoreCheckRequest request;
  for (const auto& k : keys) request.add_keys(k);
  v1::StoreCheckResponse response;
  const grpc::Status s = impl_->stub->Check(&context, request, &response);
  if (!s.ok()) return FromGrpc(s, impl_->address, "Check");
  return response.all_set();
}

absl::Status RendezvousClient::Wait(const std::vector<std::string>& keys, int64_t timeout_ms) {
  grpc::ClientContext context;
  SetDeadline(&context, timeout_ms);
  v1::StoreWaitRequest request;
  for (const auto& k : keys) request.add_keys(k);
  request.set_timeout_ms(timeout_ms);
  v1::StoreWaitResponse response;
  const grpc::Status s = impl_->stub->Wait(&context, request, &response);
  return s.ok() ? absl::OkStatus() : FromGrpc(s, impl_->address, "Wait");
}

absl::StatusOr<bool> RendezvousClient::Delete(const std::string& key) {
  grpc::ClientContext context;
  SetDeadline(&context, 0);
  v1::StoreDeleteRequest request;
  request.set_key(key);
  v1::StoreDeleteResponse response;
  const grpc::Status s = impl_->stub->Delete(&context, request, &response);
  if (!s.ok()) return FromGrpc(s, impl_->address, "Delete");
  return response.deleted();
}

absl::StatusOr<int64_t> RendezvousClient::NumKeys() {
  grpc::ClientContext context;
  SetDeadline(&context, 0);
  v1::StoreNumKeysResponse response;
  const grpc::Status s = impl_->stub->NumKeys(&context, {}, &response);
  if (!s.ok()) return FromGrpc(s, impl_->address, "NumKeys");
  return response.num_keys();
}

}  // namespace auvhunt::remote

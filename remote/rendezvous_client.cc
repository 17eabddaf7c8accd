#include "remote/rendezvous_client.h"

#include <grpcpp/grpcpp.h>

#include <atomic>
#include <chrono>

#include "absl/strings/str_cat.h"
#include "auvhunt/v1/rendezvous.grpc.pb.h"
#include "common/status_macros.h"
#include "proto/credentials.h"

namespace auvhunt::remote {
namespace {

// A call's failure as a Status naming the store and the operation.
absl::Status FromGrpc(const grpc::Status& s, const std::string& address, const char* op) {
  return absl::Status(
      static_cast<absl::StatusCode>(s.error_code()),
      absl::StrCat("rendezvous store ", address, ": ", op, ": ", s.error_message()));
}

}  // namespace

struct RendezvousClient::Impl {
  std::string address;
  int64_t connect_ms = 30000;
  std::atomic<bool> reached{false};  // a call has been answered
  std::unique_ptr<v1::RendezvousStore::Stub> stub;

  // A deadline past the store's own wait, so that its DEADLINE_EXCEEDED
  // (which names the key) arrives first. Until the store first answers, calls
  // wait for it to come up (connect_ms); after that a store that is gone
  // fails them within 10 s.
  void SetDeadline(grpc::ClientContext* context, int64_t wait_ms) const {
    const bool first = !reached.load();
    context->set_wait_for_ready(first);
    context->set_deadline(std::chrono::system_clock::now() +
                          std::chrono::milliseconds(wait_ms + (first ? connect_ms : 10000)));
  }
  // `s` as a Status; an answer marks the store reached.
  absl::Status Answer(const grpc::Status& s, const char* op) {
    if (s.error_code() != grpc::StatusCode::UNAVAILABLE &&
        s.error_code() != grpc::StatusCode::DEADLINE_EXCEEDED) {
      reached = true;
    }
    return s.ok() ? absl::OkStatus() : FromGrpc(s, address, op);
  }
};

RendezvousClient::RendezvousClient(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
RendezvousClient::~RendezvousClient() = default;

absl::StatusOr<std::unique_ptr<RendezvousClient>> RendezvousClient::Connect(
    const std::string& address, const wire::ClientSecurity& security, int64_t connect_ms) {
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(17 << 20);
  args.SetMaxSendMessageSize(17 << 20);
  auto channel = wire::OpenChannel(address, security, args);
  if (!channel.ok()) return channel.status();
  auto impl = std::make_unique<Impl>();
  impl->address = address;
  impl->connect_ms = connect_ms;
  impl->stub = v1::RendezvousStore::NewStub(*channel);
  return std::unique_ptr<RendezvousClient>(new RendezvousClient(std::move(impl)));
}

absl::Status RendezvousClient::Set(const std::string& key, const std::string& value) {
  grpc::ClientContext context;
  impl_->SetDeadline(&context, 0);
  v1::StoreSetRequest request;
  request.set_key(key);
  request.set_value(value);
  v1::StoreSetResponse response;
  const grpc::Status s = impl_->stub->Set(&context, request, &response);
  return impl_->Answer(s, "Set");
}

absl::StatusOr<std::string> RendezvousClient::Get(const std::string& key, int64_t timeout_ms) {
  grpc::ClientContext context;
  impl_->SetDeadline(&context, timeout_ms);
  v1::StoreGetRequest request;
  request.set_key(key);
  request.set_timeout_ms(timeout_ms);
  v1::StoreGetResponse response;
  const grpc::Status s = impl_->stub->Get(&context, request, &response);
  RETURN_IF_ERROR(impl_->Answer(s, "Get"));
  return response.value();
}

absl::StatusOr<int64_t> RendezvousClient::Add(const std::string& key, int64_t amount) {
  grpc::ClientContext context;
  impl_->SetDeadline(&context, 0);
  v1::StoreAddRequest request;
  request.set_key(key);
  request.set_amount(amount);
  v1::StoreAddResponse response;
  const grpc::Status s = impl_->stub->Add(&context, request, &response);
  RETURN_IF_ERROR(impl_->Answer(s, "Add"));
  return response.value();
}

absl::StatusOr<bool> RendezvousClient::Check(const std::vector<std::string>& keys) {
  grpc::ClientContext context;
  impl_->SetDeadline(&context, 0);
  v1::StoreCheckRequest request;
  for (const auto& k : keys) request.add_keys(k);
  v1::StoreCheckResponse response;
  const grpc::Status s = impl_->stub->Check(&context, request, &response);
  RETURN_IF_ERROR(impl_->Answer(s, "Check"));
  return response.all_set();
}

absl::Status RendezvousClient::Wait(const std::vector<std::string>& keys, int64_t timeout_ms) {
  grpc::ClientContext context;
  impl_->SetDeadline(&context, timeout_ms);
  v1::StoreWaitRequest request;
  for (const auto& k : keys) request.add_keys(k);
  request.set_timeout_ms(timeout_ms);
  v1::StoreWaitResponse response;
  const grpc::Status s = impl_->stub->Wait(&context, request, &response);
  return impl_->Answer(s, "Wait");
}

absl::StatusOr<bool> RendezvousClient::Delete(const std::string& key) {
  grpc::ClientContext context;
  impl_->SetDeadline(&context, 0);
  v1::StoreDeleteRequest request;
  request.set_key(key);
  v1::StoreDeleteResponse response;
  const grpc::Status s = impl_->stub->Delete(&context, request, &response);
  RETURN_IF_ERROR(impl_->Answer(s, "Delete"));
  return response.deleted();
}

absl::StatusOr<int64_t> RendezvousClient::NumKeys() {
  grpc::ClientContext context;
  impl_->SetDeadline(&context, 0);
  v1::StoreNumKeysResponse response;
  const grpc::Status s = impl_->stub->NumKeys(&context, {}, &response);
  RETURN_IF_ERROR(impl_->Answer(s, "NumKeys"));
  return response.num_keys();
}

}  // namespace auvhunt::remote

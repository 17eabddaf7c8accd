#include "learner/collective.h"

#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <torch/csrc/distributed/c10d/FileStore.hpp>
#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>

#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "common/status_macros.h"
#include "proto/credentials.h"
#include "remote/rendezvous_client.h"
#include "server/rendezvous_service.h"

namespace auvhunt::learner {
namespace {

using Millis = std::chrono::milliseconds;

// Every rank adds to its heartbeat key this often; NameStoppedRanks waits
// for more than two beats.
constexpr Millis kHeartbeatPeriod(2000);

std::string HeartbeatKey(int rank) { return absl::StrCat("heartbeat/", rank); }

Millis ToMillis(double seconds) { return Millis(static_cast<int64_t>(seconds * 1000.0)); }

// A c10d::Store over the gRPC rendezvous store: what Gloo's rendezvous
// calls, each one RPC. A failed call throws, as c10d's own stores do.
class GrpcStore : public c10d::Store {
 public:
  GrpcStore(std::unique_ptr<remote::RendezvousClient> client, Millis timeout)
      : c10d::Store(timeout), client_(std::move(client)) {}

  void set(const std::string& key, const std::vector<uint8_t>& value) override {
    Throw(client_->Set(key, std::string(value.begin(), value.end())));
  }
  std::vector<uint8_t> get(const std::string& key) override {
    auto value = client_->Get(key, timeout_.count());
    Throw(value.status());
    return std::vector<uint8_t>(value->begin(), value->end());
  }
  int64_t add(const std::string& key, int64_t amount) override {
    auto value = client_->Add(key, amount);
    Throw(value.status());
    return *value;
  }
  bool deleteKey(const std::string& key) override {
    auto deleted = client_->Delete(key);
    Throw(deleted.status());
    return *deleted;
  }
  bool check(const std::vector<std::string>& keys) override {
    auto set = client_->Check(keys);
    Throw(set.status());
    return *set;
  }
  int64_t getNumKeys() override {
    auto n = client_->NumKeys();
    Throw(n.status());
    return *n;
  }
  void wait(const std::vector<std::string>& keys) override { wait(keys, timeout_); }
  // In waits of at most the store's longest (an hour) each; c10d's
  // kNoTimeout (0) waits as long as the store's own timeout.
  void wait(const std::vector<std::string>& keys, const Millis& timeout) override {
    int64_t left = timeout.count() > 0 ? timeout.count() : timeout_.count();
    while (true) {
      const int64_t chunk = std::min<int64_t>(left, server::kMaxStoreWaitMs);
      const absl::Status s = client_->Wait(keys, chunk);
      if (s.ok()) return;
      if (s.code() != absl::StatusCode::kDeadlineExceeded || left <= chunk) Throw(s);
      left -= chunk;
    }
  }

 private:
  static void Throw(const absl::Status& s) {
    if (!s.ok()) throw std::runtime_error(s.ToString());
  }
  std::unique_ptr<remote::RendezvousClient> client_;
};

// What a c10d failure means, as a Status naming `what`.
absl::Status FromException(const std::exception& e, const std::string& what) {
  std::string message = e.what();
  // c10d appends a C++ stack trace after the first line.
  if (auto nl = message.find('\n'); nl != std::string::npos) message.resize(nl);
  if (absl::StrContains(message, "UNAUTHENTICATED")) {
    return absl::UnauthenticatedError(absl::StrCat(what, ": ", message));
  }
  if (absl::StrContains(message, "imeout") || absl::StrContains(message, "imed out") ||
      absl::StrContains(message, "DEADLINE")) {
    return absl::DeadlineExceededError(absl::StrCat(what, ": ", message));
  }
  return absl::UnavailableError(absl::StrCat(what, ": ", message));
}

// Every rank adds itself to the store's count of arrivals and waits until
// all have come: DEADLINE_EXCEEDED after store_timeout_s naming how many
// came, CANCELLED when `config.cancelled` says so. Past it, Gloo's own
// connections (whose timeout is the operations') find every peer there.
absl::Status AwaitRanks(c10d::Store& store, const CollectiveConfig& config,
                        const std::string& where) {
  int64_t arrived = store.add("arrived", 1);
  const auto deadline = std::chrono::steady_clock::now() + ToMillis(config.store_timeout_s);
  while (arrived < config.world_size) {
    if (std::chrono::steady_clock::now() > deadline) {
      return absl::DeadlineExceededError(absl::StrCat(where, ": ", arrived, " of ",
                                                      config.world_size, " ranks came within ",
                                                      config.store_timeout_s, " s"));
    }
    if (config.cancelled && config.cancelled()) {
      return absl::CancelledError(absl::StrCat(where, ": stopped while waiting for the others"));
    }
    std::this_thread::sleep_for(Millis(100));
    arrived = store.add("arrived", 0);
  }
  return absl::OkStatus();
}

}  // namespace

struct Collective::Impl {
  std::unique_ptr<server::RendezvousServer> server;  // rank 0 with the gRPC store
  c10::intrusive_ptr<c10d::Store> store;
  c10::intrusive_ptr<c10d::ProcessGroupGloo> group;
  Millis op_timeout{0};
  std::thread heartbeat;
  std::mutex mu;
  std::condition_variable wake;
  bool stopping = false;

  ~Impl() {
    {
      std::lock_guard<std::mutex> lock(mu);
      stopping = true;
    }
    wake.notify_all();
    if (heartbeat.joinable()) heartbeat.join();
    group.reset();  // before the store and its server
  }

  // Adds 1 to this rank's heartbeat every kHeartbeatPeriod until destroyed.
  void Beat(int rank) {
    std::unique_lock<std::mutex> lock(mu);
    while (!stopping) {
      try {
        store->add(HeartbeatKey(rank), 1);
      } catch (const std::exception&) {
        // A store that is gone is named where a collective fails.
      }
      wake.wait_for(lock, kHeartbeatPeriod, [&] { return stopping; });
    }
  }

  // Runs one Gloo operation to its end; a failure names `op`.
  absl::Status Run(const char* op, const std::function<c10::intrusive_ptr<c10d::Work>()>& start) {
    try {
      auto work = start();
      work->wait(op_timeout);
      return absl::OkStatus();
    } catch (const std::exception& e) {
      return FromException(e, absl::StrCat("all-reduce (", op, ")"));
    }
  }
};

absl::Status CollectiveConfig::Validate() const {
  if (world_size < 1 || world_size > 64) {
    return absl::InvalidArgumentError("--world-size: must be in [1, 64]");
  }
  if (rank < 0 || rank >= world_size) {
    return absl::InvalidArgumentError(
        absl::StrCat("--rank: must be in [0, ", world_size, ") (the --world-size)"));
  }
  if (world_size > 1 && rendezvous.empty()) {
    return absl::InvalidArgumentError(
        "--rendezvous: required with --world-size above 1 (file:PATH or HOST:PORT)");
  }
  if (absl::StartsWith(rendezvous, "file:") && rendezvous.size() == 5) {
    return absl::InvalidArgumentError("--rendezvous: file: needs a path");
  }
  if (!(store_timeout_s > 0 && store_timeout_s <= 3600)) {
    return absl::InvalidArgumentError("--store-timeout: must be in (0, 3600] s");
  }
  if (!(op_timeout_s > 0 && op_timeout_s <= 86400)) {
    return absl::InvalidArgumentError("--collective-timeout: must be in (0, 86400] s");
  }
  if (gloo_host.empty()) return absl::InvalidArgumentError("--gloo-host: must not be empty");
  if (!wire::IsLoopbackAddress(gloo_host) && !server.insecure) {
    return absl::InvalidArgumentError(absl::StrCat(
        "--gloo-host: ", gloo_host,
        " is reachable from other machines and Gloo's data traffic is not encrypted; add "
        "--insecure on a trusted network (docs/distributed.md#trust)"));
  }
  return absl::OkStatus();
}

Collective::Collective(int rank, int world_size, std::unique_ptr<Impl> impl)
    : rank_(rank), world_size_(world_size), impl_(std::move(impl)) {}

Collective::~Collective() = default;

std::unique_ptr<Collective> Collective::Alone() {
  return std::unique_ptr<Collective>(new Collective(0, 1, nullptr));
}

absl::StatusOr<std::unique_ptr<Collective>> Collective::Join(const CollectiveConfig& config) {
  RETURN_IF_ERROR(config.Validate());
  if (config.world_size == 1) return Alone();
  auto impl = std::make_unique<Impl>();
  impl->op_timeout = ToMillis(config.op_timeout_s);
  const Millis store_timeout = ToMillis(config.store_timeout_s);
  const std::string where = absl::StrCat("rendezvous ", config.rendezvous, " (rank ", config.rank,
                                         " of ", config.world_size, ")");
  try {
    if (absl::StartsWith(config.rendezvous, "file:")) {
      impl->store =
          c10::make_intrusive<c10d::FileStore>(config.rendezvous.substr(5), config.world_size);
    } else {
      if (config.rank == 0) {
        auto served = server::RendezvousServer::Start(config.rendezvous, config.server);
        if (!served.ok()) {
          return absl::Status(served.status().code(),
                              absl::StrCat("--rendezvous ", config.rendezvous,
                                           " (rank 0 serves it): ", served.status().message()));
        }
        impl->server = *std::move(served);
      }
      ASSIGN_OR_RETURN(auto client, remote::RendezvousClient::Connect(
                                        config.rendezvous, config.client, store_timeout.count()));
      impl->store = c10::make_intrusive<GrpcStore>(std::move(client), store_timeout);
      // A first call, so that a refused token says so before Gloo starts.
      impl->store->add("joined", 1);
    }
    impl->store->setTimeout(store_timeout);
    RETURN_IF_ERROR(AwaitRanks(*impl->store, config, where));
    auto options = c10d::ProcessGroupGloo::Options::create(impl->op_timeout);
    options->devices.push_back(c10d::ProcessGroupGloo::createDeviceForHostname(config.gloo_host));
    options->threads = 1;
    // The constructor is the rendezvous: every pair connects through the store.
    impl->group = c10::make_intrusive<c10d::ProcessGroupGloo>(impl->store, config.rank,
                                                              config.world_size, options);
    impl->store->add(HeartbeatKey(config.rank), 1);
  } catch (const std::exception& e) {
    return FromException(e, where);
  }
  Impl* beating = impl.get();
  impl->heartbeat = std::thread([beating, rank = config.rank] { beating->Beat(rank); });
  std::unique_ptr<Collective> joined(
      new Collective(config.rank, config.world_size, std::move(impl)));
  joined->rendezvous_is_grpc_ = !absl::StartsWith(config.rendezvous, "file:");
  return joined;
}

absl::Status Collective::AllReduceSum(std::vector<double>* values) {
  if (!distributed() || values->empty()) return absl::OkStatus();
  std::vector<at::Tensor> t{
      torch::from_blob(values->data(), {static_cast<int64_t>(values->size())}, torch::kFloat64)};
  c10d::AllreduceOptions sum;
  sum.reduceOp = c10d::ReduceOp::SUM;
  return NameStoppedRanks(impl_->Run("sum", [&] { return impl_->group->allreduce(t, sum); }));
}

absl::Status Collective::AllReduceSum(float* data, int64_t n) {
  if (!distributed() || n == 0) return absl::OkStatus();
  std::vector<at::Tensor> t{torch::from_blob(data, {n}, torch::kFloat32)};
  c10d::AllreduceOptions sum;
  sum.reduceOp = c10d::ReduceOp::SUM;
  return NameStoppedRanks(impl_->Run("gradients", [&] { return impl_->group->allreduce(t, sum); }));
}

absl::Status Collective::Broadcast(float* data, int64_t n) {
  if (!distributed() || n == 0) return absl::OkStatus();
  std::vector<at::Tensor> t{torch::from_blob(data, {n}, torch::kFloat32)};
  return NameStoppedRanks(impl_->Run("parameters", [&] { return impl_->group->broadcast(t); }));
}

absl::Status Collective::AllReduceMax(std::vector<int64_t>* values) {
  if (!distributed() || values->empty()) return absl::OkStatus();
  std::vector<at::Tensor> t{
      torch::from_blob(values->data(), {static_cast<int64_t>(values->size())}, torch::kInt64)};
  c10d::AllreduceOptions max;
  max.reduceOp = c10d::ReduceOp::MAX;
  return NameStoppedRanks(impl_->Run("max", [&] { return impl_->group->allreduce(t, max); }));
}

absl::StatusOr<std::vector<std::string>> Collective::AllGather(const std::string& mine) {
  if (!distributed()) return std::vector<std::string>{mine};
  std::vector<int64_t> sizes(world_size_, 0);
  sizes[rank_] = static_cast<int64_t>(mine.size());
  RETURN_IF_ERROR(AllReduceMax(&sizes));
  const int64_t longest = std::max<int64_t>(1, *std::max_element(sizes.begin(), sizes.end()));
  auto input = torch::zeros({longest}, torch::kUInt8);
  std::memcpy(input.data_ptr<uint8_t>(), mine.data(), mine.size());
  std::vector<std::vector<at::Tensor>> outputs(1);
  for (int r = 0; r < world_size_; ++r)
    outputs[0].push_back(torch::empty({longest}, torch::kUInt8));
  std::vector<at::Tensor> inputs{input};
  RETURN_IF_ERROR(NameStoppedRanks(
      impl_->Run("gather", [&] { return impl_->group->allgather(outputs, inputs); })));
  std::vector<std::string> all(world_size_);
  for (int r = 0; r < world_size_; ++r) {
    const auto* bytes = reinterpret_cast<const char*>(outputs[0][r].data_ptr<uint8_t>());
    all[r].assign(bytes, bytes + sizes[r]);
  }
  return all;
}

absl::Status Collective::Broadcast(std::string* text) {
  if (!distributed()) return absl::OkStatus();
  std::vector<at::Tensor> size{torch::tensor({static_cast<int64_t>(text->size())}, torch::kInt64)};
  RETURN_IF_ERROR(
      NameStoppedRanks(impl_->Run("broadcast", [&] { return impl_->group->broadcast(size); })));
  const int64_t n = size[0].item<int64_t>();
  std::vector<at::Tensor> bytes{torch::zeros({std::max<int64_t>(1, n)}, torch::kUInt8)};
  if (rank_ == 0) std::memcpy(bytes[0].data_ptr<uint8_t>(), text->data(), text->size());
  RETURN_IF_ERROR(
      NameStoppedRanks(impl_->Run("broadcast", [&] { return impl_->group->broadcast(bytes); })));
  const auto* data = reinterpret_cast<const char*>(bytes[0].data_ptr<uint8_t>());
  text->assign(data, data + n);
  return absl::OkStatus();
}

absl::Status Collective::NameStoppedRanks(const absl::Status& failure) {
  if (failure.ok() || !distributed()) return failure;
  std::vector<std::string> stopped;
  try {
    // Two readings of every heartbeat, further apart than two beats.
    std::vector<std::vector<uint8_t>> before(world_size_);
    for (int r = 0; r < world_size_; ++r) {
      if (r != rank_) before[r] = impl_->store->get(HeartbeatKey(r));
    }
    std::this_thread::sleep_for(2 * kHeartbeatPeriod + Millis(500));
    for (int r = 0; r < world_size_; ++r) {
      if (r != rank_ && impl_->store->get(HeartbeatKey(r)) == before[r]) {
        stopped.push_back(absl::StrCat("rank ", r));
      }
    }
  } catch (const std::exception&) {
    stopped.assign({rank_ != 0 && rendezvous_is_grpc_
                        ? "rank 0 (it serves the rendezvous store, which no longer answers)"
                        : "a rank (the rendezvous store no longer answers)"});
  }
  const std::string who = stopped.empty() ? std::string("a rank stopped answering")
                                          : absl::StrCat(absl::StrJoin(stopped, ", "), " stopped");
  return absl::Status(failure.code(),
                      absl::StrCat(who, " (seen by rank ", rank_, "): ", failure.message()));
}

}  // namespace auvhunt::learner

#include "remote/remote_batched_env.h"

#include <grpcpp/grpcpp.h>

#include <algorithm>
#include <chrono>
#include <future>
#include <thread>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "auvhunt/v1/world.grpc.pb.h"
#include "common/status_macros.h"
#include "proto/credentials.h"
#include "proto/wire.h"

namespace auvhunt::remote {

struct RemoteBatchedEnv::Shard {
  std::string address;
  int first_env = 0;
  int num_envs = 0;
  std::shared_ptr<grpc::Channel> channel;
  std::unique_ptr<v1::WorldService::Stub> stub;
  std::string world_id;
  // Streaming state (when config.streaming).
  std::unique_ptr<grpc::ClientContext> stream_context;
  std::unique_ptr<grpc::ClientReaderWriter<v1::StepRequest, v1::StepResponse>> stream;
  v1::StepResponse response;  // reused across steps
};

namespace {

absl::Status FromGrpc(const grpc::Status& s, const std::string& address) {
  if (s.ok()) return absl::OkStatus();
  return absl::Status(static_cast<absl::StatusCode>(s.error_code()),
                      absl::StrCat(s.error_message(), " [server ", address, "]"));
}

// Errors after which the world is rebuilt: the server went away or forgot it.
bool Recoverable(const absl::Status& s) {
  return s.code() == absl::StatusCode::kUnavailable || s.code() == absl::StatusCode::kNotFound ||
         s.code() == absl::StatusCode::kDeadlineExceeded ||
         s.code() == absl::StatusCode::kCancelled || s.code() == absl::StatusCode::kAborted;
}

}  // namespace

std::vector<std::string> SplitServers(const std::string& list) {
  std::vector<std::string> out;
  for (absl::string_view s : absl::StrSplit(list, ',', absl::SkipWhitespace())) {
    out.emplace_back(s);
  }
  return out;
}

RemoteBatchedEnv::RemoteBatchedEnv(const RemoteConfig& config) : config_(config) {}

RemoteBatchedEnv::~RemoteBatchedEnv() {
  for (auto& shard : shards_) {
    if (shard->stream) {
      shard->stream->WritesDone();
      shard->stream->Finish();
    }
    if (!shard->stub || shard->world_id.empty()) continue;
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(2));
    v1::DestroyWorldRequest request;
    request.set_world_id(shard->world_id);
    v1::DestroyWorldResponse response;
    shard->stub->DestroyWorld(&context, request, &response);
  }
}

absl::StatusOr<std::unique_ptr<RemoteBatchedEnv>> RemoteBatchedEnv::Create(
    const RemoteConfig& config) {
  if (config.servers.empty())
    return absl::InvalidArgumentError("servers: at least one is required");
  if (config.scenario.empty() == config.layout_json.empty()) {
    return absl::InvalidArgumentError("scenario or layout_json: exactly one is required");
  }
  RETURN_IF_ERROR(config.batch.Validate());
  const int n = config.batch.num_envs;
  const int s = static_cast<int>(config.servers.size());
  if (n < s) {
    return absl::InvalidArgumentError(
        absl::StrCat("num_envs: ", n, " envs cannot be spread over ", s, " servers"));
  }
  std::unique_ptr<RemoteBatchedEnv> env(new RemoteBatchedEnv(config));
  int first = 0;
  for (int i = 0; i < s; ++i) {
    auto shard = std::make_unique<Shard>();
    shard->address = config.servers[i];
    shard->first_env = first;
    shard->num_envs = n / s + (i < n % s ? 1 : 0);
    first += shard->num_envs;
    RETURN_IF_ERROR(env->Connect(shard.get()));
    RETURN_IF_ERROR(env->CreateShardWorld(shard.get()));
    env->shards_.push_back(std::move(shard));
  }
  env->episode_numbers_.assign(n, 0);
  return env;
}

absl::Status RemoteBatchedEnv::Connect(Shard* shard) {
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(256 * 1024 * 1024);
  args.SetMaxSendMessageSize(256 * 1024 * 1024);
  // Reconnect quickly after a server restart.
  args.SetInt(GRPC_ARG_INITIAL_RECONNECT_BACKOFF_MS, 100);
  args.SetInt(GRPC_ARG_MAX_RECONNECT_BACKOFF_MS, 1000);
  // A batch reply is ~100 KB at N = 64: open the HTTP/2 flow-control window
  // wide so that it never waits for a window update.
  args.SetInt(GRPC_ARG_HTTP2_STREAM_LOOKAHEAD_BYTES, 16 << 20);
  ASSIGN_OR_RETURN(shard->channel, wire::OpenChannel(shard->address, config_.security, args));
  shard->stub = v1::WorldService::NewStub(shard->channel);
  shard->stream.reset();
  shard->stream_context.reset();
  return absl::OkStatus();
}

absl::Status RemoteBatchedEnv::CreateShardWorld(Shard* shard) {
  v1::CreateWorldRequest request;
  if (!config_.scenario.empty()) {
    request.set_scenario(config_.scenario);
  } else {
    request.set_layout_json(config_.layout_json);
  }
  wire::ConfigToProto(config_.batch, request.mutable_config());
  request.mutable_config()->set_num_envs(shard->num_envs);
  request.mutable_config()->set_keep_trajectories(config_.keep_trajectories);
  request.mutable_config()->set_backend(config_.backend);
  v1::CreateWorldResponse response;
  const double wait_s = std::min(config_.rpc_timeout_s, config_.connect_timeout_s);
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() +
                       std::chrono::milliseconds(static_cast<int>(1000 * wait_s)));
  context.set_wait_for_ready(true);  // a server still starting is waited for
  const grpc::Status created = shard->stub->CreateWorld(&context, request, &response);
  if (created.error_code() == grpc::StatusCode::DEADLINE_EXCEEDED) {
    return absl::UnavailableError(
        absl::StrCat("no world server answered at ", shard->address, " within ", wait_s, " s"));
  }
  RETURN_IF_ERROR(FromGrpc(created, shard->address));
  shard->world_id = response.world_id();
  // Claims the world at once (the server destroys a world nobody has named
  // since its creation after its --unclaimed-ttl, however long the caller
  // then takes to reset it).
  {
    grpc::ClientContext claim;
    claim.set_deadline(std::chrono::system_clock::now() +
                       std::chrono::milliseconds(static_cast<int>(1000 * wait_s)));
    v1::GetSpecRequest named;
    named.set_world_id(shard->world_id);
    v1::GetSpecResponse spec;
    RETURN_IF_ERROR(FromGrpc(shard->stub->GetSpec(&claim, named, &spec), shard->address));
  }
  spec_ = wire::FromProto(response.spec());
  auto layout = geometry::ParseLayout(response.spec().layout_json());
  if (!layout.ok()) return layout.status();
  layout_ = *layout;
  return absl::OkStatus();
}

absl::Status RemoteBatchedEnv::Recover(Shard* shard, const absl::Status& cause) {
  const auto start = std::chrono::steady_clock::now();
  const auto limit = std::chrono::duration<double>(config_.reconnect_timeout_s);
  auto backoff = std::chrono::milliseconds(100);
  absl::Status last = cause;
  auto tell = [&](const std::string& line) {
    if (config_.on_reconnect) config_.on_reconnect(line);
  };
  tell(absl::StrCat("world server ", shard->address, " lost (", cause.message(),
                    "); reconnecting for up to ", config_.reconnect_timeout_s, " s"));
  while (std::chrono::steady_clock::now() - start < limit) {
    std::this_thread::sleep_for(backoff);
    backoff = std::min(backoff * 2, std::chrono::milliseconds(2000));
    RETURN_IF_ERROR(Connect(shard));
    // Probe with a short deadline so that the overall limit holds.
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(2));
    context.set_wait_for_ready(true);
    v1::ListScenariosResponse list;
    const grpc::Status ping =
        shard->stub->ListScenarios(&context, v1::ListScenariosRequest(), &list);
    if (!ping.ok()) {
      last = FromGrpc(ping, shard->address);
      continue;
    }
    const absl::Status created = CreateShardWorld(shard);
    if (created.ok()) {
      ++recoveries_;
      tell(absl::StrFormat(
          "world server %s back after %.1f s, its world rebuilt (recovery %d)", shard->address,
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(),
          recoveries_));
      return absl::OkStatus();
    }
    if (!Recoverable(created)) return created;
    last = created;
  }
  absl::Status gone =
      absl::UnavailableError(absl::StrCat("server ", shard->address, " did not come back within ",
                                          config_.reconnect_timeout_s, " s: ", last.message()));
  tell(std::string(gone.message()));
  return gone;
}

void RemoteBatchedEnv::Remember(const sim::BatchStep& step) {
  last_.observation = step.observation;
  last_.global_state = step.global_state;
  last_.information_age = step.information_age;
  last_.episode = step.episode;
}

void RemoteBatchedEnv::PrepareOutput(sim::BatchStep* out) const {
  const size_t n = num_envs(), h = spec_.num_hunters, d = spec_.observation_size();
  const size_t g = config_.batch.global_state ? spec_.global_state_size() : 0;
  out->observation.assign(n * h * d, 0.0f);
  out->reward.assign(n * h, 0.0f);
  out->reward_terms.assign(n * h * sim::kNumRewardTerms, 0.0f);
  out->terminated.assign(n, 0);
  out->truncated.assign(n, 0);
  out->outcome.assign(n, sim::Outcome::kNone);
  out->final_observation.assign(n * h * d, 0.0f);
  out->global_state.assign(n * g, 0.0f);
  out->final_global_state.assign(n * g, 0.0f);
  out->information_age.assign(n * h * (h > 0 ? h - 1 : 0), 0.0f);
  out->final_information_age.assign(n * h * (h > 0 ? h - 1 : 0), 0.0f);
  out->episode.assign(n, 0);
  out->ended.clear();
}

void RemoteBatchedEnv::Merge(const Shard& shard, const sim::BatchStep& part,
                             sim::BatchStep* out) const {
  const size_t h = spec_.num_hunters, d = spec_.observation_size();
  const size_t g = config_.batch.global_state ? spec_.global_state_size() : 0;
  const size_t f = shard.first_env, m = shard.num_envs;
  auto copy = [&](const auto& from, auto& to, size_t per_env) {
    if (from.size() < m * per_env) return;
    std::copy(from.begin(), from.begin() + m * per_env, to.begin() + f * per_env);
  };
  copy(part.observation, out->observation, h * d);
  copy(part.reward, out->reward, h);
  copy(part.reward_terms, out->reward_terms, h * sim::kNumRewardTerms);
  copy(part.terminated, out->terminated, 1);
  copy(part.truncated, out->truncated, 1);
  copy(part.outcome, out->outcome, 1);
  copy(part.final_observation, out->final_observation, h * d);
  if (g > 0) {
    copy(part.global_state, out->global_state, g);
    copy(part.final_global_state, out->final_global_state, g);
  }
  copy(part.information_age, out->information_age, h * (h - 1));
  copy(part.final_information_age, out->final_information_age, h * (h - 1));
  copy(part.episode, out->episode, 1);
  for (auto e : part.ended) {
    e.env += shard.first_env;
    out->ended.push_back(e);
  }
}

absl::Status RemoteBatchedEnv::ResetShard(Shard* shard, const std::vector<int>& local_envs,
                                          const std::vector<int64_t>& numbers,
                                          sim::BatchStep* out) {
  v1::ResetRequest request;
  request.set_world_id(shard->world_id);
  for (int k : local_envs) request.add_envs(k);
  for (int64_t e : numbers) request.add_episodes(e);
  request.set_want_global_state(config_.batch.global_state);
  for (int attempt = 0;; ++attempt) {
    v1::StepResponse response;
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() +
                         std::chrono::milliseconds(static_cast<int>(1000 * config_.rpc_timeout_s)));
    absl::Status s = FromGrpc(shard->stub->Reset(&context, request, &response), shard->address);
    if (s.ok()) return wire::FromProto(response, out);
    if (!Recoverable(s) || attempt > 0) return s;
    RETURN_IF_ERROR(Recover(shard, s));
    // A rebuilt world must be reset whole before single envs.
    if (!local_envs.empty()) {
      std::vector<int64_t> all;
      for (int k = 0; k < shard->num_envs; ++k) {
        all.push_back(episode_numbers_[shard->first_env + k]);
      }
      v1::ResetRequest whole;
      whole.set_world_id(shard->world_id);
      for (int64_t e : all) whole.add_episodes(e);
      v1::StepResponse ignored;
      grpc::ClientContext c2;
      RETURN_IF_ERROR(FromGrpc(shard->stub->Reset(&c2, whole, &ignored), shard->address));
    }
    request.set_world_id(shard->world_id);
  }
}

absl::Status RemoteBatchedEnv::Reset(sim::BatchStep* out) {
  next_episode_ = 0;
  for (int k = 0; k < num_envs(); ++k) episode_numbers_[k] = next_episode_++;
  PrepareOutput(out);
  for (auto& shard : shards_) {
    std::vector<int> envs;  // empty + explicit numbers = every env, numbered
    std::vector<int64_t> numbers;
    for (int k = 0; k < shard->num_envs; ++k) numbers.push_back(shard->first_env + k);
    sim::BatchStep part;
    RETURN_IF_ERROR(ResetShard(shard.get(), envs, numbers, &part));
    Merge(*shard, part, out);
  }
  Remember(*out);
  return absl::OkStatus();
}

absl::Status RemoteBatchedEnv::ResetEnvs(const std::vector<int>& envs, sim::BatchStep* out) {
  std::vector<uint8_t> seen(num_envs(), 0);
  for (size_t i = 0; i < envs.size(); ++i) {
    if (envs[i] < 0 || envs[i] >= num_envs()) {
      return absl::InvalidArgumentError(
          absl::StrCat("envs[", i, "]: index ", envs[i], " out of range [0, ", num_envs(), ")"));
    }
    if (seen[envs[i]]++) {
      return absl::InvalidArgumentError(
          absl::StrCat("envs[", i, "]: index ", envs[i], " repeated"));
    }
  }
  // Envs on servers with nothing to restart keep their current observations.
  PrepareOutput(out);
  out->observation = last_.observation;
  out->global_state = last_.global_state;
  out->information_age = last_.information_age;
  out->episode = last_.episode;
  for (int k : envs) episode_numbers_[k] = next_episode_++;
  for (auto& shard : shards_) {
    std::vector<int> local;
    std::vector<int64_t> numbers;
    for (int k : envs) {
      if (k >= shard->first_env && k < shard->first_env + shard->num_envs) {
        local.push_back(k - shard->first_env);
        numbers.push_back(episode_numbers_[k]);
      }
    }
    if (local.empty()) continue;
    sim::BatchStep part;
    RETURN_IF_ERROR(ResetShard(shard.get(), local, numbers, &part));
    Merge(*shard, part, out);
  }
  Remember(*out);
  return absl::OkStatus();
}

absl::Status RemoteBatchedEnv::StepShard(Shard* shard, const std::vector<float>& actions,
                                         sim::BatchStep* out) {
  const size_t per_env = static_cast<size_t>(spec_.num_hunters) * 3;
  v1::StepRequest request;
  request.set_world_id(shard->world_id);
  request.mutable_actions()->Add(actions.begin() + shard->first_env * per_env,
                                 actions.begin() + (shard->first_env + shard->num_envs) * per_env);
  request.set_want_global_state(config_.batch.global_state);
  request.set_no_auto_reset(shards_.size() > 1);
  v1::StepResponse& response = shard->response;
  response.Clear();
  absl::Status s;
  if (config_.streaming) {
    if (!shard->stream) {
      shard->stream_context = std::make_unique<grpc::ClientContext>();
      shard->stream = shard->stub->StepStream(shard->stream_context.get());
    }
    if (shard->stream->Write(request) && shard->stream->Read(&response)) {
      s = absl::OkStatus();
    } else {
      shard->stream->WritesDone();
      s = FromGrpc(shard->stream->Finish(), shard->address);
      if (s.ok())
        s = absl::UnavailableError(absl::StrCat("stream closed [server ", shard->address, "]"));
      shard->stream.reset();
      shard->stream_context.reset();
    }
  } else {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() +
                         std::chrono::milliseconds(static_cast<int>(1000 * config_.rpc_timeout_s)));
    s = FromGrpc(shard->stub->Step(&context, request, &response), shard->address);
  }
  if (s.ok()) return wire::FromProto(response, out);
  if (!Recoverable(s)) return s;
  // The server restarted or forgot the world: rebuild it and restart the
  // running episodes under their numbers; this step reports them truncated.
  RETURN_IF_ERROR(Recover(shard, s));
  std::vector<int64_t> numbers;
  for (int k = 0; k < shard->num_envs; ++k)
    numbers.push_back(episode_numbers_[shard->first_env + k]);
  RETURN_IF_ERROR(ResetShard(shard, {}, numbers, out));
  out->truncated.assign(shard->num_envs, 1);
  return absl::OkStatus();
}

absl::Status RemoteBatchedEnv::Step(const std::vector<float>& actions, sim::BatchStep* out) {
  const size_t expected = static_cast<size_t>(num_envs()) * spec_.num_hunters * 3;
  if (actions.size() != expected) {
    return absl::InvalidArgumentError(absl::StrCat("actions: expected ", expected, " numbers (",
                                                   num_envs(), " envs × ", spec_.num_hunters,
                                                   " hunters × 3), got ", actions.size()));
  }
  if (shards_.size() == 1) {
    // One server: its reply is the whole batch.
    RETURN_IF_ERROR(StepShard(shards_[0].get(), actions, out));
  } else {
    PrepareOutput(out);
    parts_.resize(shards_.size());
    std::vector<std::future<absl::Status>> futures;
    for (size_t i = 0; i < shards_.size(); ++i) {
      futures.push_back(std::async(
          std::launch::async, [&, i] { return StepShard(shards_[i].get(), actions, &parts_[i]); }));
    }
    absl::Status first_error;
    for (auto& f : futures) {
      absl::Status s = f.get();
      if (!s.ok() && first_error.ok()) first_error = s;
    }
    RETURN_IF_ERROR(first_error);
    for (size_t i = 0; i < shards_.size(); ++i) Merge(*shards_[i], parts_[i], out);
  }
  std::sort(out->ended.begin(), out->ended.end(),
            [](const auto& a, const auto& b) { return a.env < b.env; });
  if (shards_.size() == 1) {
    for (int k = 0; k < num_envs(); ++k) episode_numbers_[k] = out->episode[k];
    for (const auto& e : out->ended) next_episode_ = std::max(next_episode_, e.episode + 1);
    next_episode_ =
        std::max(next_episode_, *std::max_element(out->episode.begin(), out->episode.end()) + 1);
    Remember(*out);
    return absl::OkStatus();
  }
  // Several servers: number the restarts here, in env order, as in-process.
  for (auto& shard : shards_) {
    std::vector<int> local;
    std::vector<int64_t> numbers;
    for (const auto& e : out->ended) {
      if (e.env >= shard->first_env && e.env < shard->first_env + shard->num_envs) {
        episode_numbers_[e.env] = next_episode_++;
        local.push_back(e.env - shard->first_env);
        numbers.push_back(episode_numbers_[e.env]);
      }
    }
    if (local.empty()) continue;
    sim::BatchStep restarted;
    RETURN_IF_ERROR(ResetShard(shard.get(), local, numbers, &restarted));
    const size_t h = spec_.num_hunters, d = spec_.observation_size();
    const size_t g = config_.batch.global_state ? spec_.global_state_size() : 0;
    for (int l : local) {
      const size_t k = shard->first_env + l;
      std::copy_n(restarted.observation.begin() + l * h * d, h * d,
                  out->observation.begin() + k * h * d);
      if (g > 0) {
        std::copy_n(restarted.global_state.begin() + l * g, g, out->global_state.begin() + k * g);
      }
      std::copy_n(restarted.information_age.begin() + l * h * (h - 1), h * (h - 1),
                  out->information_age.begin() + k * h * (h - 1));
      out->episode[k] = episode_numbers_[k];
    }
  }
  Remember(*out);
  return absl::OkStatus();
}

absl::StatusOr<std::string> RemoteBatchedEnv::FetchTrajectory(int64_t episode) {
  for (auto& shard : shards_) {
    for (int index = 0; index < config_.keep_trajectories; ++index) {
      v1::GetTrajectoryRequest request;
      request.set_world_id(shard->world_id);
      request.set_index(index);
      v1::GetTrajectoryResponse response;
      grpc::ClientContext context;
      context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
      const grpc::Status s = shard->stub->GetTrajectory(&context, request, &response);
      if (!s.ok()) break;
      if (response.summary().episode() == episode) return response.trajectory_json();
    }
  }
  return absl::NotFoundError(absl::StrCat("episode ", episode, ": no server keeps its trajectory"));
}

}  // namespace auvhunt::remote

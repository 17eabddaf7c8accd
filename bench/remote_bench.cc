// Step round trips over real gRPC on loopback (unary and streaming) against
// in-process stepping of the same batch, at N = 1, 16, 64, 256. The world
// service runs in this process on a free 127.0.0.1 port; the client goes
// through RemoteBatchedEnv exactly as a learner would. Items/s = env-steps/s.
#include <benchmark/benchmark.h>
#include <grpcpp/grpcpp.h>

#include "geometry/scenarios.h"
#include "remote/remote_batched_env.h"
#include "server/world_registry.h"
#include "server/world_service.h"
#include "sim/local_batched_env.h"
#include "sim/policy.h"

namespace auvhunt {
namespace {

// One server for the whole benchmark binary.
struct Server {
  Server() : service(&registry) {
    grpc::ServerBuilder builder;
    builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port);
    builder.SetMaxReceiveMessageSize(256 << 20);
    builder.SetMaxSendMessageSize(256 << 20);
    builder.AddChannelArgument(GRPC_ARG_HTTP2_STREAM_LOOKAHEAD_BYTES, 16 << 20);
    builder.RegisterService(&service);
    server = builder.BuildAndStart();
  }
  server::WorldRegistry registry;
  server::WorldServiceImpl service;
  std::unique_ptr<grpc::Server> server;
  int port = 0;
};

Server& TheServer() {
  static Server* s = new Server();
  return *s;
}

sim::BatchConfig Config(int n) {
  sim::BatchConfig config;
  config.num_envs = n;
  config.episode.jitter = true;
  return config;
}

void Run(benchmark::State& state, sim::BatchedEnv* env) {
  sim::RandomPolicy policy(env->spec(), 1);
  sim::BatchStep step;
  (void)env->Reset(&step);
  std::vector<float> actions;
  policy.Act(step, &actions);
  for (auto _ : state) {
    const absl::Status s = env->Step(actions, &step);
    if (!s.ok()) {
      state.SkipWithError(std::string(s.message()).c_str());
      break;
    }
  }
  state.SetItemsProcessed(state.iterations() * env->num_envs());
}

void BM_InProcess(benchmark::State& state) {
  auto world = *geometry::World::Build(*geometry::LoadScenario("training"));
  auto env = *sim::LocalBatchedEnv::Create(world, Config(state.range(0)));
  Run(state, env.get());
}

void RemoteCase(benchmark::State& state, bool streaming) {
  remote::RemoteConfig rc;
  rc.servers = {"127.0.0.1:" + std::to_string(TheServer().port)};
  rc.scenario = "training";
  rc.batch = Config(state.range(0));
  rc.streaming = streaming;
  rc.keep_trajectories = 0;
  auto env = remote::RemoteBatchedEnv::Create(rc);
  if (!env.ok()) {
    state.SkipWithError(std::string(env.status().message()).c_str());
    return;
  }
  Run(state, env->get());
}

void BM_RemoteUnary(benchmark::State& state) { RemoteCase(state, false); }
void BM_RemoteStreaming(benchmark::State& state) { RemoteCase(state, true); }

BENCHMARK(BM_InProcess)->Arg(1)->Arg(16)->Arg(64)->Arg(256)->UseRealTime();
BENCHMARK(BM_RemoteUnary)->Arg(1)->Arg(16)->Arg(64)->Arg(256)->UseRealTime();
BENCHMARK(BM_RemoteStreaming)->Arg(1)->Arg(16)->Arg(64)->Arg(256)->UseRealTime();

}  // namespace
}  // namespace auvhunt

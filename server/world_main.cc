// auvhunt-world: hosts batched hunting episodes over gRPC. Thin main: parse
// flags, build the service, serve until SIGTERM/SIGINT.
#include <grpcpp/grpcpp.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "server/serve.h"
#include "server/server_security_flags.h"
#include "server/world_registry.h"
#include "server/world_service.h"

namespace {

// The server's settings, as the flags fill them.
struct WorldFlags {
  std::string listen = "127.0.0.1:50051";
  auvhunt::server::RegistryLimits limits;
  int max_message_mb = 64;
  int threads = 4;
  int max_recording_mb =
      static_cast<int>(auvhunt::server::RegistryLimits{}.max_recording_bytes >> 20);
  int max_threads = 64;
  auvhunt::wire::ServerSecurity security;
};

void AddFlags(CLI::App* app, WorldFlags* f) {
  app->add_option("--listen", f->listen, "address to serve on (port 0 picks a free port)")
      ->capture_default_str();
  app->add_option("--max-worlds", f->limits.max_worlds, "worlds hosted at once")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  app->add_option("--max-envs", f->limits.max_envs_per_world, "envs in one world")
      ->capture_default_str()
      ->check(CLI::Range(1, 4096));
  app->add_option("--max-total-envs", f->limits.max_total_envs, "envs over all worlds")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000000));
  app->add_option("--max-worlds-per-token", f->limits.max_worlds_per_owner,
                  "worlds one bearer token holds at once (default 16 with --auth-token-file; "
                  "without tokens, when given, every caller shares this one quota)")
      ->check(CLI::Range(1, 100000));
  app->add_option("--max-envs-per-token", f->limits.max_envs_per_owner,
                  "envs over the worlds of one bearer token (default 1024 with "
                  "--auth-token-file; without tokens, when given, over every caller's)")
      ->check(CLI::Range(1, 1000000));
  app->add_option("--ttl", f->limits.idle_ttl_s, "seconds before an idle world is destroyed")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 1e7));
  app->add_option("--unclaimed-ttl", f->limits.unclaimed_ttl_s,
                  "seconds before a world no call has named since its creation is destroyed "
                  "(its creator never got the id; at most --ttl)")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 1e7));
  app->add_option("--max-message-mb", f->max_message_mb,
                  "largest request accepted and reply sent (MiB); a world whose replies could "
                  "be larger is refused")
      ->capture_default_str()
      ->check(CLI::Range(1, 1024));
  app->add_option("--threads", f->threads, "threads polling for requests")
      ->capture_default_str()
      ->check(CLI::Range(1, 256));
  app->add_option("--max-recording-mb", f->max_recording_mb,
                  "memory trajectory recording (keep_trajectories) may hold over all worlds, "
                  "counted at each world's bound (MiB)")
      ->capture_default_str()
      ->check(CLI::Range(0, 1 << 20));
  auvhunt::server::AddServerSecurityFlags(app, &f->security,
                                          ", and a world belongs to its creator's");
  app->add_option("--max-handler-threads", f->max_threads,
                  "threads serving calls at once, pollers included (a call past them is "
                  "RESOURCE_EXHAUSTED)")
      ->capture_default_str()
      ->check(CLI::Range(2, 4096));
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"auvhunt-world: the world service (batched hunting episodes over gRPC)"};
  app.set_version_flag("--version", "auvhunt-world " AUVHUNT_VERSION);
  WorldFlags flags;
  AddFlags(&app, &flags);
  CLI11_PARSE(app, argc, argv);
  flags.limits.max_recording_bytes = static_cast<size_t>(flags.max_recording_mb) << 20;
  // With tokens, each has a share of its own unless told otherwise.
  if (!flags.security.auth_token_file.empty()) {
    if (flags.limits.max_worlds_per_owner == 0) flags.limits.max_worlds_per_owner = 16;
    if (flags.limits.max_envs_per_owner == 0) flags.limits.max_envs_per_owner = 1024;
  }

  // Signals are taken by a dedicated thread with sigwait.
  const sigset_t signals = auvhunt::server::BlockStopSignals();

  auvhunt::server::WorldRegistry registry(flags.limits);
  auvhunt::server::WorldServiceOptions service_options;
  service_options.max_reply_bytes = static_cast<size_t>(flags.max_message_mb) << 20;
  // A fault point for tests: CreateWorld's reply sent only after the call's
  // deadline, as when a deadline passes between the last check and the reply.
  if (const char* fault = std::getenv("AUVHUNT_FAULT");
      fault != nullptr && std::string(fault) == "create-reply-late") {
    service_options.reply_after_deadline = true;
  }
  auvhunt::server::ServeOptions serve;
  serve.name = "auvhunt-world";
  serve.listen = flags.listen;
  serve.max_message_mb = flags.max_message_mb;
  if (auto s = auvhunt::server::MakeServerSecurity(flags.security, flags.listen, &serve.credentials,
                                                   &service_options.tokens);
      !s.ok()) {
    std::fprintf(stderr, "auvhunt-world: %s\n", std::string(s.message()).c_str());
    return 2;
  }
  auvhunt::server::WorldServiceImpl service(&registry, service_options);
  // A bound on the threads gRPC adds for concurrent calls (50 concurrent
  // PlanPath calls took a --threads 1 server from 13 to 63 threads).
  grpc::ResourceQuota quota("auvhunt-world");
  quota.SetMaxThreads(std::max(flags.max_threads, flags.threads + 1));
  serve.configure = [&](grpc::ServerBuilder* builder) {
    // Batch replies are large: a wide flow-control window avoids a wait for a
    // window update on every step.
    builder->AddChannelArgument(GRPC_ARG_HTTP2_STREAM_LOOKAHEAD_BYTES, 16 << 20);
    // Pollers wait for requests; gRPC adds handler threads as load needs.
    builder->SetSyncServerOption(grpc::ServerBuilder::SyncServerOption::MIN_POLLERS, 1);
    builder->SetSyncServerOption(grpc::ServerBuilder::SyncServerOption::MAX_POLLERS, flags.threads);
    builder->SetResourceQuota(quota);
  };
  serve.periodic = [&] {
    const int expired = registry.ExpireIdle(std::chrono::steady_clock::now());
    if (expired > 0) std::fprintf(stderr, "auvhunt-world: %d idle world(s) expired\n", expired);
  };
  serve.on_stop = [](int sig) {
    std::fprintf(stderr, "auvhunt-world: signal %d, shutting down\n", sig);
  };
  return auvhunt::server::Serve(serve, &service, signals);
}

// auvhunt-learner: training runs and evaluations as jobs over gRPC
// (docs/learner_service.md). Thin main: parse flags, open the runs folder,
// build the service, serve until SIGTERM/SIGINT (running runs checkpoint and
// are recorded as interrupted).
#include <grpcpp/grpcpp.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <string>

#include "proto/credentials.h"
#include "server/child_processes.h"
#include "server/learner_service.h"
#include "server/run_store.h"
#include "server/serve.h"
#include "server/server_security_flags.h"

namespace {

struct LearnerFlags {
  std::string listen = "127.0.0.1:50052";
  std::string runs;
  std::string auvhunt;  // default: bin/auvhunt beside this binary
  auvhunt::server::LearnerServiceOptions service;
  int max_message_mb = 256;
  int max_upload_mb = 1024;
  auvhunt::wire::ServerSecurity security;
};

void AddFlags(CLI::App* app, LearnerFlags* f) {
  app->add_option("--listen", f->listen, "address to serve on (port 0 picks a free port)")
      ->capture_default_str();
  app->add_option("--runs", f->runs,
                  "folder of the runs (runs/RUN_ID: the run's files and run.json), the uploaded "
                  "demo files (demos/) and the evaluations (evaluations/); kept across restarts")
      ->required();
  app->add_option("--world", f->service.worlds,
                  "auvhunt-world servers ADDR[,ADDR] the jobs step their episodes on (default: "
                  "embedded worlds, in the job's process)");
  app->add_option("--world-tls-ca", f->service.world_security.tls_ca_file,
                  "PEM roots the world servers' certificates chain to (TLS to --world)");
  app->add_option("--world-tls-cert", f->service.world_security.tls_cert_file,
                  "client certificate for mutual TLS to --world");
  app->add_option("--world-tls-key", f->service.world_security.tls_key_file,
                  "private key of --world-tls-cert");
  app->add_option("--world-auth-token-file", f->service.world_security.auth_token_file,
                  "bearer token file the jobs send to --world");
  app->add_option("--max-runs", f->service.max_runs, "training runs at once (one core each)")
      ->capture_default_str()
      ->check(CLI::Range(1, 1024));
  app->add_option("--max-runs-per-token", f->service.max_runs_per_token,
                  "training runs one bearer token has running at once (default 1 with "
                  "--auth-token-file; without tokens, when given, every caller shares it)")
      ->check(CLI::Range(1, 1024));
  app->add_option("--max-evaluations", f->service.max_evaluations, "evaluations at once")
      ->capture_default_str()
      ->check(CLI::Range(1, 1024));
  app->add_option("--auvhunt", f->auvhunt,
                  "the auvhunt command the jobs run (default: beside this)");
  app->add_option("--max-message-mb", f->max_message_mb,
                  "largest request accepted and reply sent (MiB; ExportPolicy's files)")
      ->capture_default_str()
      ->check(CLI::Range(4, 2047));
  app->add_option("--max-upload-mb", f->max_upload_mb, "largest demo file UploadDemos takes (MiB)")
      ->capture_default_str()
      ->check(CLI::Range(1, 1 << 20));
  auvhunt::server::AddServerSecurityFlags(app, &f->security);
}

// bin/auvhunt beside this executable.
std::string DefaultAuvhunt() {
  std::error_code ec;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? "auvhunt" : (self.parent_path() / "auvhunt").string();
}

int Fail(const std::string& message) {
  std::fprintf(stderr, "auvhunt-learner: %s\n", message.c_str());
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"auvhunt-learner: the learner service (training and evaluation jobs over gRPC)"};
  app.set_version_flag("--version", "auvhunt-learner " AUVHUNT_VERSION);
  LearnerFlags flags;
  AddFlags(&app, &flags);
  CLI11_PARSE(app, argc, argv);
  flags.service.auvhunt_binary = flags.auvhunt.empty() ? DefaultAuvhunt() : flags.auvhunt;
  if (access(flags.service.auvhunt_binary.c_str(), X_OK) != 0) {
    return Fail("--auvhunt: " + flags.service.auvhunt_binary + " is not an executable");
  }
  flags.service.max_upload_bytes = static_cast<int64_t>(flags.max_upload_mb) << 20;

  const sigset_t signals = auvhunt::server::BlockStopSignals();

  auvhunt::server::RunStore store(flags.runs);
  if (auto s = store.Open(); !s.ok()) return Fail(std::string(s.message()));
  auvhunt::server::ServeOptions serve;
  serve.name = "auvhunt-learner";
  serve.listen = flags.listen;
  serve.max_message_mb = flags.max_message_mb;
  if (auto s = auvhunt::server::MakeServerSecurity(flags.security, flags.listen, &serve.credentials,
                                                   &flags.service.tokens);
      !s.ok()) {
    return Fail(std::string(s.message()));
  }
  if (flags.service.tokens.enabled() && flags.service.max_runs_per_token == 0) {
    flags.service.max_runs_per_token = 1;
  }
  auvhunt::server::ChildProcesses children;
  auvhunt::server::LearnerServiceImpl service(&store, &children, flags.service);
  serve.on_stop = [&service](int sig) {
    std::fprintf(stderr, "auvhunt-learner: signal %d, checkpointing the running runs\n", sig);
    service.StopAll();
  };
  return auvhunt::server::Serve(serve, &service, signals);
}

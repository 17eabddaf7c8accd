#include "server/serve.h"

#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/health_check_service_interface.h>

#include <chrono>
#include <cstdio>
#include <thread>

#include "absl/synchronization/notification.h"
#include "absl/time/time.h"

namespace auvhunt::server {

sigset_t BlockStopSignals() {
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  return signals;
}

int Serve(const ServeOptions& options, grpc::Service* service, const sigset_t& signals) {
  const char* name = options.name.c_str();
  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  int port = 0;
  builder.AddListeningPort(options.listen, options.credentials, &port);
  builder.SetMaxReceiveMessageSize(options.max_message_mb * 1024 * 1024);
  builder.SetMaxSendMessageSize(options.max_message_mb * 1024 * 1024);
  if (options.configure) options.configure(&builder);
  builder.RegisterService(service);
  std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
  if (!server || port == 0) {
    std::fprintf(stderr, "%s: cannot listen on %s\n", name, options.listen.c_str());
    return 1;
  }
  const std::string host = options.listen.substr(0, options.listen.rfind(':'));
  std::printf("%s listening on %s:%d\n", name, host.c_str(), port);
  std::fflush(stdout);

  absl::Notification stopped;
  std::thread periodic;
  if (options.periodic) {
    periodic = std::thread([&] {
      while (!stopped.WaitForNotificationWithTimeout(absl::Seconds(options.periodic_s))) {
        options.periodic();
      }
    });
  }
  std::thread waiter([&] {
    int sig = 0;
    sigwait(&signals, &sig);
    if (options.on_stop) options.on_stop(sig);
    server->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(5));
  });
  server->Wait();
  stopped.Notify();
  if (periodic.joinable()) periodic.join();
  waiter.join();
  std::fprintf(stderr, "%s: stopped\n", name);
  return 0;
}

}  // namespace auvhunt::server

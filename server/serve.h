// What both service mains do alike: stop signals taken by a thread of their
// own, a gRPC server with health checks and reflection on one listening
// port, its first line "NAME listening on HOST:PORT" (tests and scripts read
// the port from it), optional periodic work, and a graceful stop on SIGTERM
// or SIGINT.
#ifndef AUVHUNT_SERVER_SERVE_H_
#define AUVHUNT_SERVER_SERVE_H_

#include <grpcpp/grpcpp.h>
#include <signal.h>

#include <functional>
#include <memory>
#include <string>

namespace auvhunt::server {

// Blocks SIGINT and SIGTERM in the calling thread and in every thread it
// starts later; Serve takes them with sigwait. Call it first in main, before
// any object that starts a thread.
sigset_t BlockStopSignals();

struct ServeOptions {
  std::string name;    // "auvhunt-world": messages, first line
  std::string listen;  // HOST:PORT (PORT 0 = any free port)
  std::shared_ptr<grpc::ServerCredentials> credentials;
  int max_message_mb = 64;  // both directions
  // More settings of the builder (pollers, quotas, channel arguments).
  std::function<void(grpc::ServerBuilder*)> configure;
  // Called every periodic_s seconds while serving (null = none).
  std::function<void()> periodic;
  double periodic_s = 5.0;
  // Called on a stop signal, before the server shuts down (5 s of grace).
  std::function<void(int signal)> on_stop;
};

// Serves `service` until a stop signal of `signals`: 0 after a graceful
// stop, 1 when the port cannot be taken (said on stderr).
int Serve(const ServeOptions& options, grpc::Service* service, const sigset_t& signals);

}  // namespace auvhunt::server

#endif  // AUVHUNT_SERVER_SERVE_H_

// Handler bodies that cannot take a server down: a Status becomes the
// call's grpc::Status, an escaping exception INTERNAL, and the call's bearer
// token is checked first.
#ifndef AUVHUNT_SERVER_GUARDED_CALL_H_
#define AUVHUNT_SERVER_GUARDED_CALL_H_

#include <grpcpp/grpcpp.h>

#include <exception>
#include <string>

#include "absl/strings/str_cat.h"
#include "common/status_macros.h"
#include "proto/credentials.h"
#include "server/grpc_status.h"

namespace auvhunt::server {

// Runs a handler body, turning its Status into grpc::Status and any escaping
// exception into INTERNAL, so that no input can take the server down.
template <typename Fn>
grpc::Status Guarded(const char* rpc, Fn&& fn) {
  try {
    return ToGrpcStatus(fn());
  } catch (const std::exception& e) {
    return grpc::Status(grpc::StatusCode::INTERNAL, absl::StrCat(rpc, ": ", e.what()));
  } catch (...) {
    return grpc::Status(grpc::StatusCode::INTERNAL, absl::StrCat(rpc, ": unknown error"));
  }
}

// Guarded, once the call's bearer token is checked: `fn` gets the caller's
// identity (the owner of the worlds it may see).
template <typename Fn>
grpc::Status GuardedCall(const char* rpc, const wire::TokenCheck& tokens,
                         const grpc::ServerContextBase& context, Fn&& fn) {
  return Guarded(rpc, [&]() -> absl::Status {
    ASSIGN_OR_RETURN(const std::string owner, tokens.Caller(context));
    return fn(owner);
  });
}

}  // namespace auvhunt::server

#endif  // AUVHUNT_SERVER_GUARDED_CALL_H_

// The one place where module Status becomes grpc::Status.
#ifndef AUVHUNT_SERVER_GRPC_STATUS_H_
#define AUVHUNT_SERVER_GRPC_STATUS_H_

#include <grpcpp/support/status.h>

#include <string>

#include "absl/status/status.h"

namespace auvhunt::server {

// Same code, same message. Unknown codes become INTERNAL.
inline grpc::Status ToGrpcStatus(const absl::Status& status) {
  if (status.ok()) return grpc::Status::OK;
  const int code = static_cast<int>(status.code());
  const auto grpc_code =
      (code > 0 && code <= 16) ? static_cast<grpc::StatusCode>(code) : grpc::StatusCode::INTERNAL;
  return grpc::Status(grpc_code, std::string(status.message()));
}

}  // namespace auvhunt::server

#endif  // AUVHUNT_SERVER_GRPC_STATUS_H_

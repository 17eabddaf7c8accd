// gRPC credentials for both ends of the world service (and any later
// service): TLS from PEM files, bearer tokens checked on the server and sent
// by every client channel, and the rule that a server reachable from other
// machines is either TLS or explicitly insecure.
#ifndef AUVHUNT_PROTO_CREDENTIALS_H_
#define AUVHUNT_PROTO_CREDENTIALS_H_

#include <grpcpp/grpcpp.h>

#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "proto/security.h"

namespace auvhunt::wire {

// True for 127.0.0.0/8, ::1 and "localhost" (with or without a port).
bool IsLoopbackAddress(const std::string& address);

// The credentials to serve `listen` with. INVALID_ARGUMENT naming the flag
// for an unreadable or half-given TLS pair, or for a non-loopback address
// without TLS and without `insecure`.
absl::StatusOr<std::shared_ptr<grpc::ServerCredentials>> MakeServerCredentials(
    const ServerSecurity& security, const std::string& listen);

// The bearer tokens a server accepts: a file of one token per line (blank
// lines and lines starting with '#' skipped). INVALID_ARGUMENT naming
// `--auth-token-file` when unreadable, empty, or a token holds spaces.
absl::StatusOr<std::vector<std::string>> ReadServerTokens(const std::string& path);

// The server's check of a call's bearer token.
class TokenCheck {
 public:
  // No tokens: every call is accepted and has the empty identity.
  TokenCheck() = default;
  explicit TokenCheck(std::vector<std::string> tokens);
  bool enabled() const { return !tokens_.empty(); }
  // The caller's identity: the token of its `authorization: Bearer TOKEN`
  // metadata, or "" when no tokens are configured. UNAUTHENTICATED naming
  // `authorization` when the token is missing or not one of the accepted.
  absl::StatusOr<std::string> Caller(const grpc::ServerContextBase& context) const;

 private:
  std::vector<std::string> tokens_;
};

// A channel to `address` as `security` says: TLS when tls_ca_file is set
// (mutual with a client pair), and the token of auth_token_file sent as
// `authorization: Bearer TOKEN` on every call (also over plaintext loopback).
// INVALID_ARGUMENT naming the field for an unreadable file.
absl::StatusOr<std::shared_ptr<grpc::Channel>> OpenChannel(
    const std::string& address, const ClientSecurity& security,
    const grpc::ChannelArguments& args = grpc::ChannelArguments());

}  // namespace auvhunt::wire

#endif  // AUVHUNT_PROTO_CREDENTIALS_H_

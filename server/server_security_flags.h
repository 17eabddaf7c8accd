// The flags that say who may call a server and how its calls are protected
// (TLS files, bearer tokens, --insecure), and their gRPC credentials: one
// place for auvhunt-world and auvhunt-learner. Header-only, for the mains.
#ifndef AUVHUNT_SERVER_SERVER_SECURITY_FLAGS_H_
#define AUVHUNT_SERVER_SERVER_SECURITY_FLAGS_H_

#include <CLI/CLI.hpp>
#include <memory>
#include <string>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "proto/credentials.h"
#include "proto/security.h"

namespace auvhunt::server {

// Adds --tls-cert, --tls-key, --tls-client-ca, --auth-token-file and
// --insecure to `app`; `token_note` ends --auth-token-file's help.
inline void AddServerSecurityFlags(CLI::App* app, wire::ServerSecurity* security,
                                   const std::string& token_note = "") {
  app->add_option("--tls-cert", security->tls_cert_file,
                  "PEM certificate chain: serve TLS only (with --tls-key)");
  app->add_option("--tls-key", security->tls_key_file, "PEM private key of --tls-cert");
  app->add_option("--tls-client-ca", security->tls_client_ca_file,
                  "PEM roots: require client certificates that chain to them (mutual TLS)");
  app->add_option("--auth-token-file", security->auth_token_file,
                  absl::StrCat("accepted bearer tokens, one per line: every call but health must "
                               "carry one (metadata authorization: Bearer TOKEN)",
                               token_note));
  app->add_flag("--insecure", security->insecure,
                "allow a --listen address other machines can reach without TLS");
}

// The credentials to serve `listen` with and the tokens to check, from the
// flags; INVALID_ARGUMENT naming the flag (proto/credentials.h).
inline absl::Status MakeServerSecurity(const wire::ServerSecurity& security,
                                       const std::string& listen,
                                       std::shared_ptr<grpc::ServerCredentials>* credentials,
                                       wire::TokenCheck* tokens) {
  auto made = wire::MakeServerCredentials(security, listen);
  if (!made.ok()) return made.status();
  *credentials = *std::move(made);
  if (security.auth_token_file.empty()) return absl::OkStatus();
  auto accepted = wire::ReadServerTokens(security.auth_token_file);
  if (!accepted.ok()) return accepted.status();
  *tokens = wire::TokenCheck(*std::move(accepted));
  return absl::OkStatus();
}

}  // namespace auvhunt::server

#endif  // AUVHUNT_SERVER_SERVER_SECURITY_FLAGS_H_

// The flags that say how a command reaches its world servers securely: TLS
// roots, a client certificate for mutual TLS, and a bearer token file.
// Registered on every command that takes --server.
#ifndef AUVHUNT_CLIENTS_CLI_SERVER_FLAGS_H_
#define AUVHUNT_CLIENTS_CLI_SERVER_FLAGS_H_

#include "proto/security.h"

namespace CLI {
class App;
}  // namespace CLI

namespace auvhunt::cli {

// Adds --tls-ca, --tls-cert, --tls-key and --auth-token-file to `command`,
// filling `security` (which must outlive the parse).
void AddServerSecurityFlags(CLI::App* command, wire::ClientSecurity* security);

}  // namespace auvhunt::cli

#endif  // AUVHUNT_CLIENTS_CLI_SERVER_FLAGS_H_

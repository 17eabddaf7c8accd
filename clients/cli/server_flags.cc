#include "clients/cli/server_flags.h"

#include <CLI/CLI.hpp>

namespace auvhunt::cli {

void AddServerSecurityFlags(CLI::App* command, wire::ClientSecurity* security) {
  command->add_option("--tls-ca", security->tls_ca_file,
                      "with --server: reach it over TLS, its certificate checked against these "
                      "PEM roots");
  command->add_option("--tls-cert", security->tls_cert_file,
                      "with --tls-ca: this client's PEM certificate (mutual TLS, with --tls-key)");
  command->add_option("--tls-key", security->tls_key_file, "PEM private key of --tls-cert");
  command->add_option("--auth-token-file", security->auth_token_file,
                      "with --server: a file whose first line is the bearer token sent on "
                      "every call");
}

}  // namespace auvhunt::cli

// Who may call a world server and how its calls are protected: TLS files and
// bearer tokens, as plain data filled from flags. gRPC-free, so that the
// configs of remote clients can carry it; proto/credentials.h turns it into
// gRPC credentials.
#ifndef AUVHUNT_PROTO_SECURITY_H_
#define AUVHUNT_PROTO_SECURITY_H_

#include <string>

namespace auvhunt::wire {

// A client's side. Everything empty: a plaintext channel without a token
// (what a loopback server without TLS expects).
struct ClientSecurity {
  std::string tls_ca_file;      // PEM roots the server's certificate must chain to; set = TLS
  std::string tls_cert_file;    // with tls_key_file: this client's certificate (mutual TLS)
  std::string tls_key_file;     // PEM private key of tls_cert_file
  std::string auth_token_file;  // a file whose first line is the bearer token sent on every call
};

// A server's side. Everything empty: plaintext, no tokens, loopback only.
struct ServerSecurity {
  std::string tls_cert_file;       // PEM certificate chain; with tls_key_file: serve TLS only
  std::string tls_key_file;        // PEM private key of tls_cert_file
  std::string tls_client_ca_file;  // PEM roots: require client certificates chaining to them
  std::string auth_token_file;     // accepted bearer tokens, one per line ('#' comments)
  bool insecure = false;           // allow a non-loopback address without TLS
};

}  // namespace auvhunt::wire

#endif  // AUVHUNT_PROTO_SECURITY_H_

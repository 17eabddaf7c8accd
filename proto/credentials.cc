#include "proto/credentials.h"

#include <grpcpp/security/server_credentials.h>
#include <grpcpp/support/client_interceptor.h>

#include <algorithm>
#include <fstream>
#include <sstream>
#include <utility>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "common/file_guard.h"
#include "common/status_macros.h"

namespace auvhunt::wire {
namespace {

constexpr uint64_t kMaxPemBytes = 1 << 20;
constexpr char kAuthorization[] = "authorization";
constexpr char kBearer[] = "Bearer ";

// The text of a PEM or token file, or INVALID_ARGUMENT naming `field`.
absl::StatusOr<std::string> ReadSmallFile(const std::string& path, const char* field) {
  absl::StatusOr<std::string> text = ReadRegularFile(path, kMaxPemBytes, field);
  if (!text.ok())
    return absl::InvalidArgumentError(absl::StrCat(field, ": ", text.status().message()));
  return text;
}

// Adds the bearer token to every call's initial metadata.
class TokenInterceptor : public grpc::experimental::Interceptor {
 public:
  explicit TokenInterceptor(const std::string* header) : header_(header) {}
  void Intercept(grpc::experimental::InterceptorBatchMethods* methods) override {
    if (methods->QueryInterceptionHookPoint(
            grpc::experimental::InterceptionHookPoints::PRE_SEND_INITIAL_METADATA)) {
      methods->GetSendInitialMetadata()->insert({kAuthorization, *header_});
    }
    methods->Proceed();
  }

 private:
  const std::string* header_;
};

class TokenInterceptorFactory : public grpc::experimental::ClientInterceptorFactoryInterface {
 public:
  explicit TokenInterceptorFactory(std::string token) : header_(kBearer + std::move(token)) {}
  grpc::experimental::Interceptor* CreateClientInterceptor(
      grpc::experimental::ClientRpcInfo*) override {
    return new TokenInterceptor(&header_);
  }

 private:
  const std::string header_;
};

}  // namespace

bool IsLoopbackAddress(const std::string& address) {
  std::string host = address;
  if (absl::StartsWith(host, "[")) {  // [::1]:port
    host = host.substr(1, host.find(']') == std::string::npos ? host.size() : host.find(']') - 1);
  } else if (std::count(host.begin(), host.end(), ':') == 1) {  // host:port
    host = host.substr(0, host.find(':'));
  }
  if (absl::StartsWith(host, "ipv4:")) host = host.substr(5);
  return host == "localhost" || host == "::1" || absl::StartsWith(host, "127.");
}

absl::StatusOr<std::shared_ptr<grpc::ServerCredentials>> MakeServerCredentials(
    const ServerSecurity& security, const std::string& listen) {
  const bool has_cert = !security.tls_cert_file.empty(), has_key = !security.tls_key_file.empty();
  if (has_cert != has_key) {
    return absl::InvalidArgumentError(
        "--tls-cert / --tls-key: give both (the certificate and its private key) or neither");
  }
  if (!has_cert) {
    if (!security.tls_client_ca_file.empty()) {
      return absl::InvalidArgumentError("--tls-client-ca: needs --tls-cert and --tls-key");
    }
    if (!IsLoopbackAddress(listen) && !security.insecure) {
      return absl::InvalidArgumentError(absl::StrCat(
          "--listen: ", listen,
          " is reachable from other machines; serve it with --tls-cert/--tls-key, or say "
          "--insecure to serve it in plaintext"));
    }
    return grpc::InsecureServerCredentials();
  }
  grpc::SslServerCredentialsOptions options;
  grpc::SslServerCredentialsOptions::PemKeyCertPair pair;
  ASSIGN_OR_RETURN(pair.cert_chain, ReadSmallFile(security.tls_cert_file, "--tls-cert"));
  ASSIGN_OR_RETURN(pair.private_key, ReadSmallFile(security.tls_key_file, "--tls-key"));
  options.pem_key_cert_pairs.push_back(std::move(pair));
  if (!security.tls_client_ca_file.empty()) {
    ASSIGN_OR_RETURN(options.pem_root_certs,
                     ReadSmallFile(security.tls_client_ca_file, "--tls-client-ca"));
    options.client_certificate_request = GRPC_SSL_REQUEST_AND_REQUIRE_CLIENT_CERTIFICATE_AND_VERIFY;
  }
  return grpc::SslServerCredentials(options);
}

absl::StatusOr<std::vector<std::string>> ReadServerTokens(const std::string& path) {
  ASSIGN_OR_RETURN(const std::string text, ReadSmallFile(path, "--auth-token-file"));
  std::vector<std::string> tokens;
  std::istringstream lines(text);
  std::string line;
  int number = 0;
  while (std::getline(lines, line)) {
    ++number;
    const std::string token(absl::StripAsciiWhitespace(line));
    if (token.empty() || token[0] == '#') continue;
    for (char c : token) {
      if (absl::ascii_isspace(static_cast<unsigned char>(c)) || !absl::ascii_isprint(c)) {
        return absl::InvalidArgumentError(
            absl::StrCat("--auth-token-file: ", path, ":", number,
                         ": a token is printable text without spaces"));
      }
    }
    tokens.push_back(token);
  }
  if (tokens.empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat("--auth-token-file: ", path, ": holds no token"));
  }
  return tokens;
}

TokenCheck::TokenCheck(std::vector<std::string> tokens) : tokens_(std::move(tokens)) {}

absl::StatusOr<std::string> TokenCheck::Caller(const grpc::ServerContextBase& context) const {
  if (tokens_.empty()) return std::string();
  const auto& metadata = context.client_metadata();
  auto it = metadata.find(kAuthorization);
  if (it == metadata.end()) {
    return absl::UnauthenticatedError(
        "authorization: this server needs a bearer token (--auth-token-file)");
  }
  const absl::string_view value(it->second.data(), it->second.size());
  if (absl::StartsWith(value, kBearer)) {
    const absl::string_view token = value.substr(sizeof(kBearer) - 1);
    for (const std::string& accepted : tokens_) {
      // Compared in full, whatever the first difference, to keep timing flat.
      if (accepted.size() != token.size()) continue;
      unsigned char diff = 0;
      for (size_t i = 0; i < token.size(); ++i) diff |= accepted[i] ^ token[i];
      if (diff == 0) return accepted;
    }
  }
  return absl::UnauthenticatedError(
      "authorization: the bearer token is not one this server accepts");
}

absl::StatusOr<std::shared_ptr<grpc::Channel>> OpenChannel(const std::string& address,
                                                           const ClientSecurity& security,
                                                           const grpc::ChannelArguments& args) {
  std::shared_ptr<grpc::ChannelCredentials> credentials = grpc::InsecureChannelCredentials();
  if (!security.tls_ca_file.empty()) {
    grpc::SslCredentialsOptions options;
    ASSIGN_OR_RETURN(options.pem_root_certs, ReadSmallFile(security.tls_ca_file, "--tls-ca"));
    if (security.tls_cert_file.empty() != security.tls_key_file.empty()) {
      return absl::InvalidArgumentError(
          "--tls-cert / --tls-key: give both (the client certificate and its key) or neither");
    }
    if (!security.tls_cert_file.empty()) {
      ASSIGN_OR_RETURN(options.pem_cert_chain, ReadSmallFile(security.tls_cert_file, "--tls-cert"));
      ASSIGN_OR_RETURN(options.pem_private_key, ReadSmallFile(security.tls_key_file, "--tls-key"));
    }
    credentials = grpc::SslCredentials(options);
  } else if (!security.tls_cert_file.empty() || !security.tls_key_file.empty()) {
    return absl::InvalidArgumentError("--tls-cert / --tls-key: need --tls-ca (TLS)");
  }
  if (security.auth_token_file.empty()) {
    return grpc::CreateCustomChannel(address, credentials, args);
  }
  ASSIGN_OR_RETURN(const std::string text,
                   ReadSmallFile(security.auth_token_file, "--auth-token-file"));
  const std::string token(absl::StripAsciiWhitespace(text.substr(0, text.find('\n'))));
  if (token.empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat("--auth-token-file: ", security.auth_token_file, ": its first line is empty"));
  }
  std::vector<std::unique_ptr<grpc::experimental::ClientInterceptorFactoryInterface>> interceptors;
  interceptors.push_back(std::make_unique<TokenInterceptorFactory>(token));
  return grpc::experimental::CreateCustomChannelWithInterceptors(address, credentials, args,
                                                                 std::move(interceptors));
}

}  // namespace auvhunt::wire

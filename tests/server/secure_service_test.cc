// The world service behind TLS and bearer tokens, over real gRPC on
// loopback: certificates made at test time with Debian's openssl, a server
// started with them, and clients with and without the token.
#include <grpcpp/generic/generic_stub.h>
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>
#include <regex>
#include <string>
#include <vector>

#include "auvhunt/v1/world.grpc.pb.h"
#include "proto/credentials.h"
#include "remote/remote_batched_env.h"
#include "tests/server/server_process.h"

namespace auvhunt {
namespace {

namespace fs = std::filesystem;
using testing::ServerProcess;

// A scratch folder with a self-signed server certificate for 127.0.0.1, a
// client certificate, and token files.
class Credentials {
 public:
  Credentials() {
    dir_ = fs::temp_directory_path() / ("auvhunt-tls-" + std::to_string(getpid()));
    fs::create_directories(dir_);
    for (const char* name : {"server", "client"}) {
      const std::string command =
          "openssl req -x509 -newkey rsa:2048 -nodes -days 1 -subj /CN=" + std::string(name) +
          " -addext subjectAltName=IP:127.0.0.1,DNS:localhost -keyout " + Path(name) +
          ".key -out " + Path(name) + ".pem > /dev/null 2>&1";
      ok_ = ok_ && std::system(command.c_str()) == 0;
    }
    Write("tokens", "# accepted tokens\nalpha-token\n\nbeta-token\n");
    Write("alpha", "alpha-token\n");
    Write("beta", "beta-token\n");
    Write("wrong", "gamma-token\n");
    Write("empty", "# no token yet\n\n");
  }
  ~Credentials() { fs::remove_all(dir_); }
  bool ok() const { return ok_; }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  // A client of `server` over TLS (trusting the server's certificate) with
  // the token file `token` ("" = none).
  std::unique_ptr<v1::WorldService::Stub> Client(const ServerProcess& server,
                                                 const std::string& token,
                                                 bool client_certificate = false) const {
    wire::ClientSecurity security;
    security.tls_ca_file = Path("server.pem");
    if (!token.empty()) security.auth_token_file = Path(token);
    if (client_certificate) {
      security.tls_cert_file = Path("client.pem");
      security.tls_key_file = Path("client.key");
    }
    auto channel = wire::OpenChannel(server.address(), security);
    EXPECT_TRUE(channel.ok()) << channel.status();
    return v1::WorldService::NewStub(*channel);
  }

 private:
  void Write(const std::string& name, const std::string& text) {
    std::ofstream(Path(name)) << text;
  }
  fs::path dir_;
  bool ok_ = true;
};

grpc::Status CreateWorld(v1::WorldService::Stub* stub, std::string* id, int num_envs = 0) {
  v1::CreateWorldRequest request;
  request.set_scenario("training");
  if (num_envs > 0) request.mutable_config()->set_num_envs(num_envs);
  v1::CreateWorldResponse response;
  grpc::ClientContext context;
  const grpc::Status s = stub->CreateWorld(&context, request, &response);
  *id = response.world_id();
  return s;
}

grpc::Status GetSpec(v1::WorldService::Stub* stub, const std::string& id) {
  v1::GetSpecRequest request;
  request.set_world_id(id);
  v1::GetSpecResponse response;
  grpc::ClientContext context;
  return stub->GetSpec(&context, request, &response);
}

grpc::Status Destroy(v1::WorldService::Stub* stub, const std::string& id) {
  v1::DestroyWorldRequest request;
  request.set_world_id(id);
  v1::DestroyWorldResponse response;
  grpc::ClientContext context;
  return stub->DestroyWorld(&context, request, &response);
}

TEST(SecureServiceTest, TlsAndTokensGuardEveryCallAndEveryWorld) {
  Credentials files;
  ASSERT_TRUE(files.ok()) << "openssl could not make the test certificates";
  ServerProcess server(0, {"--tls-cert", files.Path("server.pem"), "--tls-key",
                           files.Path("server.key"), "--auth-token-file", files.Path("tokens")});
  ASSERT_GT(server.port(), 0);

  auto alpha = files.Client(server, "alpha");
  std::string id;
  ASSERT_TRUE(CreateWorld(alpha.get(), &id).ok());
  EXPECT_TRUE(std::regex_match(id, std::regex("w[0-9a-f]{32}"))) << id;
  EXPECT_TRUE(GetSpec(alpha.get(), id).ok());

  // Without a token, or with one the server does not hold: UNAUTHENTICATED.
  for (const char* token : {"", "wrong"}) {
    auto stranger = files.Client(server, token);
    grpc::ClientContext context;
    v1::ListScenariosResponse list;
    const grpc::Status s = stranger->ListScenarios(&context, {}, &list);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::UNAUTHENTICATED) << token;
    EXPECT_NE(s.error_message().find("authorization"), std::string::npos) << s.error_message();
    EXPECT_EQ(GetSpec(stranger.get(), id).error_code(), grpc::StatusCode::UNAUTHENTICATED);
    std::string none;
    EXPECT_EQ(CreateWorld(stranger.get(), &none).error_code(), grpc::StatusCode::UNAUTHENTICATED);
  }
  // Another token's client cannot see alpha's world, let alone destroy it.
  auto beta = files.Client(server, "beta");
  EXPECT_EQ(GetSpec(beta.get(), id).error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_EQ(Destroy(beta.get(), id).error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_TRUE(GetSpec(alpha.get(), id).ok());

  // Health is answered without a token.
  {
    wire::ClientSecurity security;
    security.tls_ca_file = files.Path("server.pem");
    grpc::GenericStub generic(*wire::OpenChannel(server.address(), security));
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(5));
    grpc::Slice empty("");
    grpc::ByteBuffer request(&empty, 1), response;
    grpc::Status status;
    bool done = false;
    std::mutex mu;
    std::condition_variable cv;
    generic.UnaryCall(&context, "/grpc.health.v1.Health/Check", grpc::StubOptions(), &request,
                      &response, [&](grpc::Status s) {
                        std::lock_guard<std::mutex> lock(mu);
                        status = s;
                        done = true;
                        cv.notify_one();
                      });
    std::unique_lock<std::mutex> lock(mu);
    cv.wait(lock, [&] { return done; });
    EXPECT_TRUE(status.ok()) << status.error_message();
  }

  // A plaintext client cannot talk to a TLS server at all.
  {
    auto plain = v1::WorldService::NewStub(
        grpc::CreateChannel(server.address(), grpc::InsecureChannelCredentials()));
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(3));
    v1::ListScenariosResponse list;
    EXPECT_FALSE(plain->ListScenarios(&context, {}, &list).ok());
  }

  // The remote environment speaks TLS and tokens like any client.
  {
    remote::RemoteConfig rc;
    rc.servers = {server.address()};
    rc.scenario = "training";
    rc.batch.num_envs = 2;
    rc.security.tls_ca_file = files.Path("server.pem");
    rc.security.auth_token_file = files.Path("beta");
    auto env = remote::RemoteBatchedEnv::Create(rc);
    ASSERT_TRUE(env.ok()) << env.status();
    sim::BatchStep step;
    ASSERT_TRUE((*env)->Reset(&step).ok());
    ASSERT_TRUE((*env)->Step(std::vector<float>(2 * 6 * 3, 0.0f), &step).ok());
    rc.security.auth_token_file = files.Path("wrong");
    auto refused = remote::RemoteBatchedEnv::Create(rc);
    EXPECT_EQ(refused.status().code(), absl::StatusCode::kUnauthenticated) << refused.status();
  }
  EXPECT_TRUE(Destroy(alpha.get(), id).ok());
  EXPECT_EQ(server.Stop(), 0);
}

// Each token has its own quota of worlds: one at its quota is refused with
// RESOURCE_EXHAUSTED naming the quota and its flag, while another token still
// gets worlds; an id of a megabyte is not echoed back whole.
TEST(SecureServiceTest, EachTokenHasItsOwnQuotaOfWorlds) {
  Credentials files;
  ASSERT_TRUE(files.ok()) << "openssl could not make the test certificates";
  ServerProcess server(
      0, {"--tls-cert", files.Path("server.pem"), "--tls-key", files.Path("server.key"),
          "--auth-token-file", files.Path("tokens"), "--max-worlds-per-token", "2"});
  ASSERT_GT(server.port(), 0);
  auto alpha = files.Client(server, "alpha");
  auto beta = files.Client(server, "beta");
  std::string a1, a2, a3, b1;
  ASSERT_TRUE(CreateWorld(alpha.get(), &a1).ok());
  ASSERT_TRUE(CreateWorld(alpha.get(), &a2).ok());
  const grpc::Status full = CreateWorld(alpha.get(), &a3);
  EXPECT_EQ(full.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << full.error_message();
  EXPECT_NE(full.error_message().find("quota of 2 worlds (--max-worlds-per-token)"),
            std::string::npos)
      << full.error_message();
  EXPECT_TRUE(CreateWorld(beta.get(), &b1).ok());  // beta's quota is its own
  ASSERT_TRUE(Destroy(alpha.get(), a1).ok());
  EXPECT_TRUE(CreateWorld(alpha.get(), &a3).ok());  // room again after a destroy
  const grpc::Status long_id = GetSpec(alpha.get(), "w" + std::string(1 << 20, 'f'));
  EXPECT_EQ(long_id.error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_LT(long_id.error_message().size(), 200u);
  EXPECT_NE(long_id.error_message().find("1048577 bytes"), std::string::npos)
      << long_id.error_message();
}

TEST(SecureServiceTest, EachTokenHasItsOwnQuotaOfEnvs) {
  Credentials files;
  ASSERT_TRUE(files.ok()) << "openssl could not make the test certificates";
  ServerProcess server(
      0, {"--tls-cert", files.Path("server.pem"), "--tls-key", files.Path("server.key"),
          "--auth-token-file", files.Path("tokens"), "--max-envs-per-token", "8"});
  ASSERT_GT(server.port(), 0);
  auto alpha = files.Client(server, "alpha");
  auto beta = files.Client(server, "beta");
  std::string a1, a2, b1;
  ASSERT_TRUE(CreateWorld(alpha.get(), &a1, 6).ok());
  const grpc::Status full = CreateWorld(alpha.get(), &a2, 3);
  EXPECT_EQ(full.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << full.error_message();
  EXPECT_NE(full.error_message().find("quota of 8 (--max-envs-per-token)"), std::string::npos)
      << full.error_message();
  EXPECT_TRUE(CreateWorld(alpha.get(), &a2, 2).ok());  // 6 + 2 fit
  EXPECT_TRUE(CreateWorld(beta.get(), &b1, 8).ok());   // beta's quota is its own
}

TEST(SecureServiceTest, MutualTlsRefusesAClientWithoutItsCertificate) {
  Credentials files;
  ASSERT_TRUE(files.ok());
  ServerProcess server(0, {"--tls-cert", files.Path("server.pem"), "--tls-key",
                           files.Path("server.key"), "--tls-client-ca", files.Path("client.pem")});
  ASSERT_GT(server.port(), 0);
  auto with = files.Client(server, "", true);
  std::string id;
  ASSERT_TRUE(CreateWorld(with.get(), &id).ok());
  auto without = files.Client(server, "", false);
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(3));
  v1::ListScenariosResponse list;
  EXPECT_FALSE(without->ListScenarios(&context, {}, &list).ok());
}

// What a server refuses to start with, each naming the flag.
TEST(SecureServiceTest, UnsafeOrBrokenSettingsStopTheServerWithTheFlag) {
  Credentials files;
  ASSERT_TRUE(files.ok());
  struct Case {
    std::string flags;
    const char* message;
  };
  const std::vector<Case> cases = {
      {"--listen 0.0.0.0:0", "--insecure"},
      {"--listen [::]:0", "--insecure"},
      {"--listen 127.0.0.1:0 --tls-cert " + files.Path("server.pem"), "--tls-key"},
      {"--listen 127.0.0.1:0 --tls-client-ca " + files.Path("client.pem"), "--tls-client-ca"},
      {"--listen 127.0.0.1:0 --tls-cert /nonexistent.pem --tls-key " + files.Path("server.key"),
       "--tls-cert"},
      {"--listen 127.0.0.1:0 --auth-token-file " + files.Path("missing"), "--auth-token-file"},
      {"--listen 127.0.0.1:0 --auth-token-file " + files.Path("empty"), "holds no token"},
  };
  for (const Case& c : cases) {
    const std::string command = testing::WorldBinary() + " " + c.flags + " 2>&1";
    std::FILE* pipe = popen(command.c_str(), "r");
    ASSERT_NE(pipe, nullptr);
    std::string out;
    char buffer[512];
    while (std::fgets(buffer, sizeof buffer, pipe) != nullptr) out += buffer;
    const int status = pclose(pipe);
    EXPECT_EQ(WEXITSTATUS(status), 2) << c.flags << ": " << out;
    EXPECT_NE(out.find(c.message), std::string::npos) << c.flags << ": " << out;
  }
  // A loopback address in plaintext, and any address with --insecure, start.
  EXPECT_TRUE(wire::IsLoopbackAddress("127.0.0.1:50051"));
  EXPECT_TRUE(wire::IsLoopbackAddress("[::1]:50051"));
  EXPECT_TRUE(wire::IsLoopbackAddress("localhost:0"));
  EXPECT_FALSE(wire::IsLoopbackAddress("0.0.0.0:50051"));
  EXPECT_FALSE(wire::IsLoopbackAddress("[::]:50051"));
  EXPECT_FALSE(wire::IsLoopbackAddress("10.1.2.3:50051"));
}

}  // namespace
}  // namespace auvhunt

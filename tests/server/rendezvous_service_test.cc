// The rendezvous store of data-parallel runs (server/rendezvous_service.h)
// over real gRPC on loopback: what c10d's ranks call works, bad requests get
// codes naming the field, and a caller without the run's token is refused.
#include "server/rendezvous_service.h"

#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <string>
#include <thread>

#include "remote/rendezvous_client.h"

namespace auvhunt {
namespace {

struct Store {
  std::unique_ptr<server::RendezvousServer> server;
  std::unique_ptr<remote::RendezvousClient> client;
};

Store Serve(const wire::ServerSecurity& security, const wire::ClientSecurity& client) {
  Store s;
  auto server = server::RendezvousServer::Start("127.0.0.1:0", security);
  EXPECT_TRUE(server.ok()) << server.status();
  s.server = *std::move(server);
  auto c = remote::RendezvousClient::Connect("127.0.0.1:" + std::to_string(s.server->port()),
                                             client, 5000);
  EXPECT_TRUE(c.ok()) << c.status();
  s.client = *std::move(c);
  return s;
}

TEST(RendezvousServiceTest, KeysAreSetWaitedForCountedAndDeleted) {
  Store s = Serve({}, {});
  remote::RendezvousClient& c = *s.client;
  // A Get waits for a key another caller sets later.
  std::thread later([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    EXPECT_TRUE(c.Set("rank1/address", "10.0.0.2:4000").ok());
  });
  auto value = c.Get("rank1/address", 5000);
  later.join();
  ASSERT_TRUE(value.ok()) << value.status();
  EXPECT_EQ(*value, "10.0.0.2:4000");
  EXPECT_EQ(*c.Add("arrived", 1), 1);
  EXPECT_EQ(*c.Add("arrived", 2), 3);
  EXPECT_TRUE(*c.Check({"arrived", "rank1/address"}));
  EXPECT_FALSE(*c.Check({"arrived", "nobody"}));
  EXPECT_TRUE(c.Wait({"arrived"}, 100).ok());
  EXPECT_EQ(*c.NumKeys(), 2);
  EXPECT_TRUE(*c.Delete("arrived"));
  EXPECT_FALSE(*c.Delete("arrived"));
  EXPECT_EQ(*c.NumKeys(), 1);
}

TEST(RendezvousServiceTest, BadRequestsNameTheirField) {
  Store s = Serve({}, {});
  remote::RendezvousClient& c = *s.client;
  struct Bad {
    absl::Status status;
    absl::StatusCode code;
    std::string expect;
  } bad[] = {
      {c.Set("", "x"), absl::StatusCode::kInvalidArgument, "key: must be 1 to 1024 bytes"},
      {c.Set(std::string(2000, 'k'), "x"), absl::StatusCode::kInvalidArgument, "key:"},
      {c.Get("k", -1).status(), absl::StatusCode::kInvalidArgument, "timeout_ms: must be in"},
      {c.Get("never", 100).status(), absl::StatusCode::kDeadlineExceeded,
       "key \"never\" was not set within 100 ms"},
      {c.Wait({"a", ""}, 10), absl::StatusCode::kInvalidArgument, "keys[1]"},
      {c.Wait({"never"}, 50), absl::StatusCode::kDeadlineExceeded, "\"never\""},
  };
  for (const Bad& b : bad) {
    EXPECT_EQ(b.status.code(), b.code) << b.status;
    EXPECT_NE(std::string(b.status.message()).find(b.expect), std::string::npos) << b.status;
  }
  ASSERT_TRUE(c.Set("text", "not a number").ok());
  const auto added = c.Add("text", 1);
  EXPECT_EQ(added.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(std::string(added.status().message()).find("holds something other than a number"),
            std::string::npos);
}

TEST(RendezvousServiceTest, OnlyTheRunsTokenIsServed) {
  const std::string token = ::testing::TempDir() + "/rendezvous.token";
  std::ofstream(token) << "the-run-token\n";
  const std::string other = ::testing::TempDir() + "/rendezvous.other";
  std::ofstream(other) << "someone-else\n";
  wire::ServerSecurity security;
  security.auth_token_file = token;
  wire::ClientSecurity with;
  with.auth_token_file = token;
  Store s = Serve(security, with);
  EXPECT_TRUE(s.client->Set("k", "v").ok());
  const std::string address = "127.0.0.1:" + std::to_string(s.server->port());
  for (const std::string& file : {std::string(), other}) {
    wire::ClientSecurity without;
    without.auth_token_file = file;
    auto c = remote::RendezvousClient::Connect(address, without, 5000);
    ASSERT_TRUE(c.ok());
    const absl::Status refused = (*c)->Set("k", "mine");
    EXPECT_EQ(refused.code(), absl::StatusCode::kUnauthenticated) << refused;
    EXPECT_NE(std::string(refused.message()).find("authorization"), std::string::npos) << refused;
  }
  EXPECT_EQ(*s.client->Get("k", 100), "v");
  // A non-loopback address without TLS is refused unless told otherwise.
  const auto open = server::RendezvousServer::Start("0.0.0.0:0", {});
  EXPECT_EQ(open.status().code(), absl::StatusCode::kInvalidArgument) << open.status();
}

}  // namespace
}  // namespace auvhunt

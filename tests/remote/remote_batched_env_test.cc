// The batched environment over real gRPC on loopback (remote/): the same
// episodes as in-process for the same seeds, over one or two real
// auvhunt-world processes, through a server restart and a server that stays
// away.
#include "remote/remote_batched_env.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <thread>
#include <vector>

#include "geometry/scenarios.h"
#include "sim/env_spec_json.h"
#include "sim/evaluation.h"
#include "sim/local_batched_env.h"
#include "sim/scripted_policy.h"
#include "tests/server/server_process.h"

namespace auvhunt {
namespace {

using testing::ServerProcess;

// One server for the suite; the tests that stop servers start their own.
class RemoteBatchedEnvTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    server_ = new ServerProcess();
    ASSERT_GT(server_->port(), 0) << "could not start " << testing::WorldBinary();
  }
  static void TearDownTestSuite() {
    EXPECT_EQ(server_->Stop(), 0) << "graceful shutdown on SIGTERM";
    delete server_;
  }

  static ServerProcess* server_;
};

ServerProcess* RemoteBatchedEnvTest::server_ = nullptr;

sim::BatchConfig JitteredConfig(int envs) {
  sim::BatchConfig config;
  config.num_envs = envs;
  config.seed = 77;
  config.episode.jitter = true;
  config.episode.max_steps = 150;
  return config;
}

// The scripted hunters on `env`, decoding with the spec it reports.
std::vector<sim::EpisodeSummary> RunScripted(sim::BatchedEnv* env, int episodes) {
  sim::ScriptedPolicy policy(env->spec());
  auto results = sim::RunEpisodes(env, &policy, episodes);
  EXPECT_TRUE(results.ok()) << results.status();
  return results.ok() ? *results : std::vector<sim::EpisodeSummary>{};
}

TEST_F(RemoteBatchedEnvTest, EqualsInProcessForTheSameSeed) {
  auto layout = *geometry::LoadScenario("training");
  auto world = *geometry::World::Build(layout);
  auto local = *sim::LocalBatchedEnv::Create(world, JitteredConfig(4));
  const auto expected = RunScripted(local.get(), 10);
  for (bool streaming : {false, true}) {
    remote::RemoteConfig rc;
    rc.servers = {server_->address()};
    rc.scenario = "training";
    rc.batch = JitteredConfig(4);
    rc.streaming = streaming;
    auto remote = remote::RemoteBatchedEnv::Create(rc);
    ASSERT_TRUE(remote.ok()) << remote.status();
    // The remote env describes itself as the local one does, configuration
    // included.
    EXPECT_EQ(sim::SpecDifference(local->spec(), (*remote)->spec()), "");
    const auto got = RunScripted(remote->get(), 10);
    ASSERT_EQ(got.size(), expected.size());
    for (size_t i = 0; i < got.size(); ++i) {
      EXPECT_EQ(got[i].outcome, expected[i].outcome) << i;
      EXPECT_EQ(got[i].steps, expected[i].steps) << i;
      EXPECT_EQ(got[i].mean_return, expected[i].mean_return) << i;
    }
  }
}

// A lossy acoustic channel gives the same per-link views and ages over gRPC,
// also in the final rows of the episodes that end, and the same observation
// variants.
TEST_F(RemoteBatchedEnvTest, LossyChannelEqualsInProcess) {
  auto layout = *geometry::LoadScenario("training");
  auto world = *geometry::World::Build(layout);
  sim::BatchConfig config = JitteredConfig(3);
  config.episode.max_steps = 20;
  config.episode.delay.loss_probability = 0.3;
  config.episode.delay.extra_latency_max = 2;
  // Observation variants cross the wire as settings of the world's episodes.
  config.episode.evader_velocity = true;
  config.episode.ring_gaps = true;
  auto local = *sim::LocalBatchedEnv::Create(world, config);
  remote::RemoteConfig rc;
  rc.servers = {server_->address()};
  rc.scenario = "training";
  rc.batch = config;
  auto remote = remote::RemoteBatchedEnv::Create(rc);
  ASSERT_TRUE(remote.ok()) << remote.status();
  sim::BatchStep a, b;
  ASSERT_TRUE(local->Reset(&a).ok());
  ASSERT_TRUE((*remote)->Reset(&b).ok());
  std::vector<float> actions(3 * 6 * 3, 0.5f);
  int ended = 0;
  for (int t = 0; t < 45; ++t) {
    ASSERT_TRUE(local->Step(actions, &a).ok());
    ASSERT_TRUE((*remote)->Step(actions, &b).ok());
    ASSERT_EQ(a.observation, b.observation) << "t=" << t;
    ASSERT_EQ(a.information_age, b.information_age) << "t=" << t;
    ASSERT_EQ(a.final_information_age, b.final_information_age) << "t=" << t;
    ended += a.ended.size();
  }
  EXPECT_GT(ended, 0);
  EXPECT_GT(*std::max_element(a.information_age.begin(), a.information_age.end()), 2.0f);
}

TEST(RemoteBatchedEnvServersTest, SpreadOverTwoServersEqualsInProcess) {
  ServerProcess a, b;
  ASSERT_GT(a.port(), 0);
  ASSERT_GT(b.port(), 0);
  auto layout = *geometry::LoadScenario("test-a");
  auto world = *geometry::World::Build(layout);
  auto local = *sim::LocalBatchedEnv::Create(world, JitteredConfig(5));
  const auto expected = RunScripted(local.get(), 12);
  remote::RemoteConfig rc;
  rc.servers = {a.address(), b.address()};
  rc.scenario = "test-a";
  rc.batch = JitteredConfig(5);
  auto remote = remote::RemoteBatchedEnv::Create(rc);
  ASSERT_TRUE(remote.ok()) << remote.status();
  const auto got = RunScripted(remote->get(), 12);
  ASSERT_EQ(got.size(), expected.size());
  for (size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].seed, expected[i].seed);
    EXPECT_EQ(got[i].outcome, expected[i].outcome) << i;
    EXPECT_EQ(got[i].steps, expected[i].steps) << i;
  }
}

// A generated set of layouts, made by the servers from its name, runs the
// same episodes on the same layouts as in-process, spread over two servers.
TEST(RemoteBatchedEnvServersTest, AGeneratedSetOverTwoServersEqualsInProcess) {
  ServerProcess a, b;
  ASSERT_GT(a.port(), 0);
  ASSERT_GT(b.port(), 0);
  std::vector<std::shared_ptr<const geometry::World>> worlds;
  const auto layouts = geometry::LoadLayoutSet("gen:5000000:3");
  ASSERT_TRUE(layouts.ok()) << layouts.status();
  for (const auto& layout : *layouts) {
    worlds.push_back(*geometry::World::Build(layout));
  }
  sim::BatchConfig config = JitteredConfig(4);
  config.layout_offset = 2;
  auto local = *sim::LocalBatchedEnv::Create(worlds, config);
  const auto expected = RunScripted(local.get(), 9);
  remote::RemoteConfig rc;
  rc.servers = {a.address(), b.address()};
  rc.scenario = "gen:5000000:3";
  rc.batch = config;
  auto remote = remote::RemoteBatchedEnv::Create(rc);
  ASSERT_TRUE(remote.ok()) << remote.status();
  EXPECT_EQ((*remote)->layout().name, worlds[0]->layout().name);
  const auto got = RunScripted(remote->get(), 9);
  ASSERT_EQ(got.size(), expected.size());
  for (size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].seed, expected[i].seed);
    EXPECT_EQ(got[i].outcome, expected[i].outcome) << i;
    EXPECT_EQ(got[i].steps, expected[i].steps) << i;
    EXPECT_EQ(got[i].mean_return, expected[i].mean_return) << i;
  }
  // A malformed set is refused by the server, naming the field.
  rc.scenario = "gen:5000000:0";
  auto bad = remote::RemoteBatchedEnv::Create(rc);
  EXPECT_EQ(bad.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(bad.status().message().find("scenario: \"gen:5000000:0\": COUNT"), std::string::npos)
      << bad.status();
}

TEST(RemoteBatchedEnvServersTest, SurvivesAServerRestartMidRun) {
  auto server = std::make_unique<ServerProcess>();
  ASSERT_GT(server->port(), 0);
  const int port = server->port();
  remote::RemoteConfig rc;
  rc.servers = {server->address()};
  rc.scenario = "training";
  rc.batch = JitteredConfig(3);
  std::vector<std::string> told;  // what `train` writes to its log
  rc.on_reconnect = [&](const std::string& line) { told.push_back(line); };
  auto remote = remote::RemoteBatchedEnv::Create(rc);
  ASSERT_TRUE(remote.ok()) << remote.status();
  sim::BatchStep step;
  ASSERT_TRUE((*remote)->Reset(&step).ok());
  std::vector<float> actions(3 * 6 * 3, 0.2f);
  for (int t = 0; t < 20; ++t) ASSERT_TRUE((*remote)->Step(actions, &step).ok());
  server->Kill();
  std::thread restart([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    server = std::make_unique<ServerProcess>(port);
  });
  const absl::Status during = (*remote)->Step(actions, &step);
  restart.join();
  ASSERT_GT(server->port(), 0);
  ASSERT_TRUE(during.ok()) << during;
  EXPECT_EQ((*remote)->recoveries(), 1);
  ASSERT_EQ(told.size(), 2u);
  EXPECT_NE(told[0].find("world server " + server->address() + " lost"), std::string::npos)
      << told[0];
  EXPECT_NE(told[1].find("back after"), std::string::npos) << told[1];
  EXPECT_NE(told[1].find("(recovery 1)"), std::string::npos) << told[1];
  EXPECT_TRUE(std::all_of(step.truncated.begin(), step.truncated.end(), [](auto t) { return t; }));
  for (int t = 0; t < 20; ++t) ASSERT_TRUE((*remote)->Step(actions, &step).ok());
}

// The client names its world as soon as it is made, so a slow first reset
// (demos loaded, pretraining) finds it still there past --unclaimed-ttl.
TEST(RemoteBatchedEnvServersTest, ItsWorldIsClaimedAtCreation) {
  ServerProcess server(0, {"--unclaimed-ttl", "1"});
  ASSERT_GT(server.port(), 0);
  remote::RemoteConfig rc;
  rc.servers = {server.address()};
  rc.scenario = "training";
  rc.batch = JitteredConfig(2);
  auto remote = remote::RemoteBatchedEnv::Create(rc);
  ASSERT_TRUE(remote.ok()) << remote.status();
  std::this_thread::sleep_for(std::chrono::seconds(7));  // past the TTL and the 5 s reaper
  sim::BatchStep step;
  ASSERT_TRUE((*remote)->Reset(&step).ok());
  EXPECT_EQ((*remote)->recoveries(), 0) << "the world was not rebuilt";
}

TEST(RemoteBatchedEnvServersTest, AServerThatStaysAwayFailsClearly) {
  auto server = std::make_unique<ServerProcess>();
  ASSERT_GT(server->port(), 0);
  remote::RemoteConfig rc;
  rc.servers = {server->address()};
  rc.scenario = "training";
  rc.batch = JitteredConfig(1);
  rc.reconnect_timeout_s = 2.0;
  std::vector<std::string> told;
  rc.on_reconnect = [&](const std::string& line) { told.push_back(line); };
  auto remote = remote::RemoteBatchedEnv::Create(rc);
  ASSERT_TRUE(remote.ok()) << remote.status();
  sim::BatchStep step;
  ASSERT_TRUE((*remote)->Reset(&step).ok());
  server->Kill();
  const auto start = std::chrono::steady_clock::now();
  const absl::Status s = (*remote)->Step(std::vector<float>(18, 0.0f), &step);
  const double waited =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(s.code(), absl::StatusCode::kUnavailable);
  EXPECT_NE(s.message().find("did not come back"), std::string::npos) << s;
  EXPECT_LT(waited, 30.0) << "no hang";
  ASSERT_EQ(told.size(), 2u);
  EXPECT_NE(told[1].find("did not come back"), std::string::npos) << told[1];
}

}  // namespace
}  // namespace auvhunt

// `auvhunt train` on several ranks (docs/distributed.md), as a user runs it:
// `--workers 2` and its resume on one rank; a rank killed with SIGKILL (the
// other stops naming it, the run resumes with complete metrics); ranks that
// meet through the gRPC rendezvous store with the run's token, one without
// it refused; ranks of different runs refused naming the field.
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "nlohmann/json.hpp"
#include "tests/cli/cli_runner.h"

namespace auvhunt {
namespace {
namespace fs = std::filesystem;

// A short MAPPO run with the curriculum into `out`.
std::string RunFlags(const std::string& out) {
  return "train --algo mappo --curriculum capture --scenario training --envs 4 "
         "--rollout-steps 16 --hidden 16 --eval-every-steps 0 -q --out " +
         out;
}

std::string Read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

struct Rows {
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> header;
  int column(const std::string& name) const {
    for (size_t i = 0; i < header.size(); ++i) {
      if (header[i] == name) return static_cast<int>(i);
    }
    return -1;
  }
};

Rows ReadCsv(const std::string& path) {
  Rows csv;
  std::ifstream in(path);
  std::string line;
  bool first = true;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream s(line);
    std::string cell;
    while (std::getline(s, cell, ',')) cells.push_back(cell);
    if (first) {
      csv.header = cells;
      first = false;
    } else {
      csv.rows.push_back(cells);
    }
  }
  return csv;
}

// metrics.csv numbers its episodes 0, 1, … without a gap, every row as wide
// as the header, every seed once, as many as the latest checkpoint counted;
// `ranks` gets the ranks that wrote rows.
void ExpectCompleteMetrics(const std::string& out, std::set<std::string>* ranks) {
  const Rows m = ReadCsv(out + "/metrics.csv");
  const int episode = m.column("episode"), seed = m.column("seed_episode"), rank = m.column("rank");
  std::set<std::string> seeds;
  ASSERT_GE(rank, 0) << "metrics.csv of a run on ranks has a rank column";
  for (size_t i = 0; i < m.rows.size(); ++i) {
    ASSERT_EQ(m.rows[i].size(), m.header.size()) << "row " << i << " has another width";
    EXPECT_EQ(m.rows[i][episode], std::to_string(i)) << "row " << i;
    EXPECT_TRUE(seeds.insert(m.rows[i][seed]).second) << "seed episode " << m.rows[i][seed];
    ranks->insert(m.rows[i][rank]);
  }
  const nlohmann::json state = nlohmann::json::parse(Read(LatestCheckpoint(out) + "/state.json"));
  EXPECT_EQ(static_cast<size_t>(state["episodes"].get<int>()), m.rows.size());
}

std::set<std::string> CompleteMetricsRanks(const std::string& out) {
  std::set<std::string> ranks;
  ExpectCompleteMetrics(out, &ranks);
  return ranks;
}

// `auvhunt ARGS` started in the background, its output into `log`; with
// `own_group`, in a process group of its own (as a terminal's job).
pid_t Start(const std::string& args, const std::string& log, bool own_group = false) {
  const pid_t pid = fork();
  if (pid == 0) {
    if (own_group) setpgid(0, 0);
    const std::string cmd = "exec " + BinDir() + "/auvhunt " + args + " > " + log + " 2>&1";
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    std::_Exit(127);
  }
  return pid;
}

// The exit status of `pid`, waiting at most `limit` (−1: still running,
// then killed).
int Wait(pid_t pid, std::chrono::seconds limit) {
  const auto end = std::chrono::steady_clock::now() + limit;
  int status = 0;
  while (waitpid(pid, &status, WNOHANG) != pid) {
    if (std::chrono::steady_clock::now() > end) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

int FreePort() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = 0;
  bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr);
  socklen_t len = sizeof addr;
  getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
  close(fd);
  return ntohs(addr.sin_port);
}

std::string Fresh(const std::string& name) {
  const std::string path = ::testing::TempDir() + "/" + name;
  fs::remove_all(path);
  return path;
}

TEST(TrainRanksTest, TwoWorkersTrainOneRunThatResumesOnOneRank) {
  const std::string out = Fresh("ranks_two");
  const Result two = RunCli(RunFlags(out) + " --env-steps 1024 --workers 2");
  ASSERT_EQ(two.exit_code, 0) << two.output;
  EXPECT_NE(two.output.find("2 ranks started"), std::string::npos) << two.output;
  EXPECT_TRUE(fs::exists(out + "/ranks/1.log"));
  EXPECT_EQ(CompleteMetricsRanks(out), (std::set<std::string>{"0", "1"}));
  const nlohmann::json first = nlohmann::json::parse(Read(LatestCheckpoint(out) + "/state.json"));
  // Both ranks' steps count: 2 ranks × 4 envs × 16 steps per iteration.
  EXPECT_EQ(first["env_steps"].get<int64_t>() % 128, 0) << first.dump();
  const Result one = RunCli(RunFlags(out) + " --env-steps 2048 --resume");
  ASSERT_EQ(one.exit_code, 0) << one.output;
  EXPECT_EQ(CompleteMetricsRanks(out), (std::set<std::string>{"0", "1"}));
  const nlohmann::json after = nlohmann::json::parse(Read(LatestCheckpoint(out) + "/state.json"));
  EXPECT_GE(after["env_steps"].get<int64_t>(), 2048);
  // A run of one process resumed on two ranks starts past every episode it
  // began: no seed twice.
  const std::string single = Fresh("ranks_single");
  ASSERT_EQ(RunCli(RunFlags(single) + " --env-steps 512").exit_code, 0);
  const Result grown = RunCli(RunFlags(single) + " --env-steps 1536 --resume --workers 2");
  ASSERT_EQ(grown.exit_code, 0) << grown.output;
  EXPECT_EQ(CompleteMetricsRanks(single), (std::set<std::string>{"0", "1"}));
  // --workers is the on-policy learner's.
  const Result sac = RunCli("train --algo sac --episodes 2 --workers 2 -q --out " + out + "-sac");
  EXPECT_EQ(sac.exit_code, 2);
  EXPECT_NE(sac.output.find("--workers: data-parallel training is for --algo mappo"),
            std::string::npos)
      << sac.output;
  // A predictor that learns in each process apart would differ between ranks.
  const Result mlp =
      RunCli(RunFlags(out + "-mlp") + " --env-steps 512 --predictor mlp --workers 2");
  EXPECT_EQ(mlp.exit_code, 2);
  EXPECT_NE(mlp.output.find("--workers: the mlp predictor learns in each process"),
            std::string::npos)
      << mlp.output;
}

// Ctrl-C at a terminal reaches the whole foreground process group: the
// launcher alone takes it and passes one stop on, and the ranks checkpoint.
TEST(TrainRanksTest, ACtrlCStopsEveryRankWithACheckpoint) {
  const std::string out = Fresh("ranks_ctrl_c");
  fs::remove(out + ".log");
  const pid_t group = Start(RunFlags(out) + " --env-steps 2000000 --workers 2", out + ".log",
                            /*own_group=*/true);
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (Read(out + ".log").find("training mappo") == std::string::npos &&
         std::chrono::steady_clock::now() < end) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  std::this_thread::sleep_for(std::chrono::seconds(2));  // a few iterations
  kill(-group, SIGINT);
  EXPECT_EQ(Wait(group, std::chrono::seconds(60)), 0) << Read(out + ".log");
  ASSERT_TRUE(fs::exists(out + "/latest")) << Read(out + ".log");
  EXPECT_EQ(CompleteMetricsRanks(out), (std::set<std::string>{"0", "1"}));
}

TEST(TrainRanksTest, AKilledRankStopsTheOtherNamingItAndTheRunResumes) {
  const std::string out = Fresh("ranks_killed");
  const std::string store = Fresh("ranks_killed.store");
  const std::string ranks = RunFlags(out) +
                            " --env-steps 2000000 --checkpoint-every-steps 1024 --world-size 2 "
                            "--collective-timeout 60 --rendezvous file:" +
                            store;
  const pid_t rank0 = Start(ranks + " --rank 0", out + ".rank0.log");
  const pid_t rank1 = Start(ranks + " --rank 1", out + ".rank1.log");
  // Once the run has a checkpoint, rank 1 is killed.
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (!fs::exists(out + "/latest") && std::chrono::steady_clock::now() < end) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ASSERT_TRUE(fs::exists(out + "/latest")) << Read(out + ".rank0.log");
  kill(rank1, SIGKILL);
  EXPECT_EQ(Wait(rank1, std::chrono::seconds(10)), 128 + SIGKILL);
  // Rank 0 stops with an error naming rank 1, well within its 60 s timeout.
  EXPECT_EQ(Wait(rank0, std::chrono::seconds(60)), 2) << Read(out + ".rank0.log");
  const std::string said = Read(out + ".rank0.log");
  EXPECT_NE(said.find("rank 1 stopped"), std::string::npos) << said;
  // The run resumes from its last checkpoint; its metrics are whole.
  const nlohmann::json before = nlohmann::json::parse(Read(LatestCheckpoint(out) + "/state.json"));
  const int64_t steps = before["env_steps"].get<int64_t>();
  const Result resumed =
      RunCli(RunFlags(out) + " --env-steps " + std::to_string(steps + 512) + " --resume");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  CompleteMetricsRanks(out);
}

TEST(TrainRanksTest, RanksMeetThroughTheGrpcStoreOnlyWithTheRunsToken) {
  const std::string out = Fresh("ranks_grpc");
  const std::string token = ::testing::TempDir() + "/ranks_grpc.token";
  std::ofstream(token) << "run-token-1234\n";
  const std::string wrong = ::testing::TempDir() + "/ranks_grpc.wrong";
  std::ofstream(wrong) << "another-token\n";
  const std::string address = "127.0.0.1:" + std::to_string(FreePort());
  const std::string ranks = RunFlags(out) + " --env-steps 512 --world-size 2 --rendezvous " +
                            address + " --store-timeout 20";
  const pid_t rank0 = Start(ranks + " --rank 0 --rendezvous-token-file " + token, out + ".0.log");
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // rank 0 serves the store
  // A rank without the run's token cannot join.
  const Result refused = RunCli(ranks + " --rank 1 --rendezvous-token-file " + wrong);
  EXPECT_EQ(refused.exit_code, 2) << refused.output;
  EXPECT_NE(refused.output.find("UNAUTHENTICATED"), std::string::npos) << refused.output;
  const Result without = RunCli(ranks + " --rank 1");
  EXPECT_EQ(without.exit_code, 2) << without.output;
  EXPECT_NE(without.output.find("authorization"), std::string::npos) << without.output;
  // With it, the two train the run.
  const Result joined = RunCli(ranks + " --rank 1 --rendezvous-token-file " + token);
  EXPECT_EQ(joined.exit_code, 0) << joined.output;
  EXPECT_EQ(Wait(rank0, std::chrono::seconds(60)), 0) << Read(out + ".0.log");
  EXPECT_EQ(CompleteMetricsRanks(out), (std::set<std::string>{"0", "1"}));
}

TEST(TrainRanksTest, RanksOfDifferentRunsAndARendezvousNobodyComesToAreRefused) {
  const std::string out = Fresh("ranks_differ");
  const std::string store = Fresh("ranks_differ.store");
  const std::string ranks =
      " --env-steps 512 --world-size 2 --store-timeout 20 --rendezvous file:" + store;
  const pid_t rank0 = Start(RunFlags(out) + ranks + " --rank 0", out + ".0.log");
  const Result other = RunCli(RunFlags(out) + " --clip 0.3" + ranks + " --rank 1");
  EXPECT_EQ(other.exit_code, 2) << other.output;
  EXPECT_NE(other.output.find("rank 1 runs another run than rank 0"), std::string::npos)
      << other.output;
  EXPECT_NE(other.output.find("clip"), std::string::npos) << other.output;
  EXPECT_EQ(Wait(rank0, std::chrono::seconds(60)), 2);
  EXPECT_NE(Read(out + ".0.log").find("clip"), std::string::npos) << Read(out + ".0.log");
  // Alone at a rendezvous: refused after its timeout, naming it.
  const Result alone =
      RunCli(RunFlags(Fresh("ranks_alone")) + " --env-steps 512 --world-size 2 " +
             "--store-timeout 2 --rank 0 --rendezvous file:" + Fresh("ranks_alone.store"));
  EXPECT_EQ(alone.exit_code, 2) << alone.output;
  EXPECT_NE(alone.output.find("rendezvous file:"), std::string::npos) << alone.output;
}

}  // namespace
}  // namespace auvhunt

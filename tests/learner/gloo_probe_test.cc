// The engine data-parallel training would use, as Debian's libtorch ships it:
// two processes on this machine meet through a c10d::FileStore and
// all-reduce a tensor over c10d::ProcessGroupGloo on loopback; a rendezvous
// whose peer never comes fails after its timeout, naming the wait.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <torch/torch.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <functional>
#include <string>
#include <torch/csrc/distributed/c10d/FileStore.hpp>
#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <vector>

#include "tests/learner/forked_ranks.h"

namespace auvhunt {
namespace {

// Rank `rank` of `world`: meets the others through the store at `path`,
// all-reduces {rank + 1, 10 (rank + 1)} (sum) and returns the result, or
// throws what c10d throws.
std::vector<float> AllReduceOnce(int rank, int world, const std::string& path,
                                 std::chrono::milliseconds timeout) {
  auto store = c10::make_intrusive<c10d::FileStore>(path, world);
  store->setTimeout(timeout);  // a peer's key not written within it
  auto options = c10d::ProcessGroupGloo::Options::create(timeout);
  options->devices.push_back(c10d::ProcessGroupGloo::createDeviceForHostname("127.0.0.1"));
  // The constructor is the rendezvous: every pair connects through the store.
  auto group = c10::make_intrusive<c10d::ProcessGroupGloo>(store, rank, world, options);
  std::vector<at::Tensor> tensors{
      torch::tensor({static_cast<float>(rank + 1), static_cast<float>(10 * (rank + 1))})};
  c10d::AllreduceOptions sum;
  sum.reduceOp = c10d::ReduceOp::SUM;
  group->allreduce(tensors, sum)->wait(timeout);
  return {tensors[0][0].item<float>(), tensors[0][1].item<float>()};
}

using testing::ExitStatus;
using testing::InChild;

std::string FreshStorePath(const char* name) {
  const std::string path = ::testing::TempDir() + "/" + name + "-" + std::to_string(getpid());
  std::filesystem::remove(path);  // a stale store would hold a dead rank's address
  return path;
}

TEST(GlooProbeTest, TwoProcessesAllReduceOverAFileStore) {
  const std::string path = FreshStorePath("gloo-store");
  const auto timeout = std::chrono::seconds(30);
  std::vector<pid_t> ranks;
  for (int rank = 0; rank < 2; ++rank) {
    ranks.push_back(InChild([=] {
      const std::vector<float> sum = AllReduceOnce(rank, 2, path, timeout);
      return sum == std::vector<float>{3.0f, 30.0f};
    }));
  }
  for (int rank = 0; rank < 2; ++rank) {
    EXPECT_EQ(ExitStatus(ranks[rank]), 0) << "rank " << rank << " did not get {3, 30}";
  }
}

TEST(GlooProbeTest, ARendezvousWhosePeerNeverComesFailsAfterItsTimeout) {
  const std::string path = FreshStorePath("gloo-alone");
  const pid_t alone = InChild([=] {
    try {
      AllReduceOnce(0, 2, path, std::chrono::seconds(2));
    } catch (const std::exception& e) {
      const std::string what = e.what();
      std::fprintf(stderr, "rank 0 alone: %s\n", what.substr(0, 200).c_str());
      return what.find("imeout") != std::string::npos;  // "Wait timeout", FileStore.cpp
    }
    return false;  // it met nobody and did not fail
  });
  EXPECT_EQ(ExitStatus(alone), 0) << "rank 0 alone should fail with a timeout";
}

}  // namespace
}  // namespace auvhunt

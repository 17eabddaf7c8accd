// Data-parallel MAPPO (docs/distributed.md): two ranks on loopback, each
// given half of a rollout, update like one rank given all of it with its
// minibatch k the union of the ranks' minibatch k; and the collective's
// gather and broadcast of text. Ranks are forked children that meet through
// a c10d::FileStore, as `train --workers` ranks do.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <torch/torch.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "learner/collective.h"
#include "learner/mappo_agent.h"
#include "tests/learner/forked_ranks.h"

namespace auvhunt::learner {
namespace {

constexpr int kHunters = 2, kObs = 5, kValue = 7, kRowsPerRank = 64;

MappoConfig SmallConfig() {
  MappoConfig c;
  c.hidden = 16;
  c.epochs = 2;
  c.minibatches = 4;
  c.lr = 3e-3;
  return c;
}

// A rollout of `rows` rows sampled from a fresh agent of seed 7.
PpoBatch WholeBatch(int rows) {
  MappoAgent sampler(kHunters, kObs, kValue, SmallConfig(), 7);
  PpoBatch b;
  b.size = rows;
  std::mt19937 rng(11);
  std::normal_distribution<float> n(0, 1);
  b.obs.resize(rows * kObs);
  for (auto& x : b.obs) x = n(rng);
  b.value_in.resize(rows * kValue);
  for (auto& x : b.value_in) x = n(rng);
  std::vector<float> actions;
  sampler.Sample(b.obs, rows / kHunters, &b.u, &b.log_prob, &actions);
  b.advantage.resize(rows);
  b.ret.resize(rows);
  for (int r = 0; r < rows; ++r) {
    b.advantage[r] = n(rng) + 0.5f;
    b.ret[r] = 3 * n(rng) + 1;
  }
  return b;
}

// Rows [from, from + count) of `b`, with `orders`.
PpoBatch Shard(const PpoBatch& b, int from, int count, std::vector<std::vector<int64_t>> orders) {
  PpoBatch s;
  s.size = count;
  auto rows = [&](const std::vector<float>& v, int width) {
    return std::vector<float>(v.begin() + from * width, v.begin() + (from + count) * width);
  };
  s.obs = rows(b.obs, kObs);
  s.value_in = rows(b.value_in, kValue);
  s.u = rows(b.u, 3);
  s.log_prob = rows(b.log_prob, 1);
  s.advantage = rows(b.advantage, 1);
  s.ret = rows(b.ret, 1);
  s.orders = std::move(orders);
  return s;
}

// What the trained agent computes on fixed rows (actor means, log σ,
// values) and the sum of its parameters' squares.
std::vector<float> Outputs(MappoAgent* agent) {
  const PpoBatch probe = WholeBatch(16);
  std::vector<float> mean, log_std, values;
  agent->Distribution(probe.obs, 16, &mean, &log_std);
  agent->Values(probe.value_in, 16, &values);
  mean.insert(mean.end(), log_std.begin(), log_std.end());
  mean.insert(mean.end(), values.begin(), values.end());
  // The parameters themselves: the sum of their squares.
  mean.push_back(static_cast<float>(agent->ParameterChecksum()));
  return mean;
}

using testing::ExitStatus;
using testing::InChild;

CollectiveConfig Ranks(int rank, const std::string& store) {
  CollectiveConfig c;
  c.rank = rank;
  c.world_size = 2;
  c.rendezvous = "file:" + store;
  c.store_timeout_s = 30;
  c.op_timeout_s = 60;
  return c;
}

// In a forked rank: one torch thread, and rank `rank` of two joined through
// `store`; null, said on stderr, when it cannot join.
std::unique_ptr<Collective> JoinRank(int rank, const std::string& store) {
  at::set_num_threads(1);
  auto collective = Collective::Join(Ranks(rank, store));
  if (!collective.ok()) {
    std::fprintf(stderr, "rank %d: %s\n", rank, collective.status().ToString().c_str());
    return nullptr;
  }
  return *std::move(collective);
}

std::string FreshPath(const std::string& name) {
  const std::string path = ::testing::TempDir() + "/" + name + "-" + std::to_string(getpid());
  std::filesystem::remove(path);
  return path;
}

void WriteFloats(const std::string& path, const std::vector<float>& v) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(v.size() * 4));
}

std::vector<float> ReadFloats(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::vector<float> v;
  float x;
  while (in.read(reinterpret_cast<char*>(&x), 4)) v.push_back(x);
  return v;
}

TEST(DataParallelTest, TwoRanksOnHalvesUpdateLikeOneRankOnTheWhole) {
  const MappoConfig config = SmallConfig();
  const int per = kRowsPerRank / config.minibatches;
  // Each rank's own order of its rows per epoch.
  std::vector<std::vector<std::vector<int64_t>>> orders(2);
  std::mt19937 shuffle(5);
  for (int r = 0; r < 2; ++r) {
    for (int e = 0; e < config.epochs; ++e) {
      std::vector<int64_t> o(kRowsPerRank);
      std::iota(o.begin(), o.end(), 0);
      std::shuffle(o.begin(), o.end(), shuffle);
      orders[r].push_back(o);
    }
  }
  const std::string store = FreshPath("dp-store");
  std::vector<std::string> results;
  std::vector<pid_t> ranks;
  for (int r = 0; r < 2; ++r) {
    results.push_back(FreshPath("dp-rank" + std::to_string(r)));
    ranks.push_back(InChild([&, r] {
      const std::unique_ptr<Collective> collective = JoinRank(r, store);
      if (collective == nullptr) return false;
      // Rank 1 starts from other weights: the broadcast gives it rank 0's.
      MappoAgent agent(kHunters, kObs, kValue, config, r == 0 ? 7 : 99);
      agent.set_collective(collective.get());
      if (!agent.BroadcastParameters().ok()) return false;
      const PpoBatch whole = WholeBatch(2 * kRowsPerRank);
      const auto stats = agent.Learn(Shard(whole, r * kRowsPerRank, kRowsPerRank, orders[r]));
      if (!stats.ok()) {
        std::fprintf(stderr, "rank %d: %s\n", r, stats.status().ToString().c_str());
        return false;
      }
      WriteFloats(results[r], Outputs(&agent));
      return true;
    }));
  }
  for (int r = 0; r < 2; ++r) ASSERT_EQ(ExitStatus(ranks[r]), 0) << "rank " << r;

  // One rank on the whole rollout: minibatch k of epoch e is the union of
  // the ranks' minibatch k (rank 1's rows after rank 0's).
  std::vector<std::vector<int64_t>> union_orders(config.epochs);
  for (int e = 0; e < config.epochs; ++e) {
    for (int k = 0; k < config.minibatches; ++k) {
      for (int r = 0; r < 2; ++r) {
        for (int i = k * per; i < (k + 1) * per; ++i) {
          union_orders[e].push_back(orders[r][e][i] + r * kRowsPerRank);
        }
      }
    }
  }
  MappoConfig single = config;  // minibatches of 2 × per rows
  MappoAgent alone(kHunters, kObs, kValue, single, 7);
  PpoBatch whole = WholeBatch(2 * kRowsPerRank);
  whole.orders = union_orders;
  ASSERT_TRUE(alone.Learn(whole).ok());
  const std::vector<float> expect = Outputs(&alone);
  MappoAgent untrained(kHunters, kObs, kValue, config, 7);
  const std::vector<float> before = Outputs(&untrained);
  double moved = 0.0;
  for (size_t i = 0; i < expect.size(); ++i)
    moved = std::max(moved, double(std::abs(expect[i] - before[i])));
  ASSERT_GT(moved, 1e-3) << "the update should move the outputs";
  // The ranks hold the very same networks.
  EXPECT_EQ(ReadFloats(results[0]), ReadFloats(results[1]));
  for (int r = 0; r < 2; ++r) {
    const std::vector<float> got = ReadFloats(results[r]);
    ASSERT_EQ(got.size(), expect.size()) << "rank " << r;
    for (size_t i = 0; i < expect.size(); ++i) {
      EXPECT_NEAR(got[i], expect[i], 2e-4 * (1 + std::abs(expect[i])))
          << "rank " << r << " output " << i;
    }
  }
}

TEST(DataParallelTest, RanksGatherAndBroadcastText) {
  const std::string store = FreshPath("dp-text");
  std::vector<pid_t> ranks;
  for (int r = 0; r < 2; ++r) {
    ranks.push_back(InChild([&, r] {
      const std::unique_ptr<Collective> collective = JoinRank(r, store);
      if (collective == nullptr) return false;
      Collective& c = *collective;
      auto all = c.AllGather(r == 0 ? "zero" : std::string(1000, 'x'));
      std::string text = r == 0 ? "from rank 0" : "";
      std::vector<int64_t> max{r, 10 - r};
      std::vector<double> sum{r + 0.5};
      return all.ok() && all->size() == 2 && (*all)[0] == "zero" &&
             (*all)[1] == std::string(1000, 'x') && c.Broadcast(&text).ok() &&
             text == "from rank 0" && c.AllReduceMax(&max).ok() && max[0] == 1 && max[1] == 10 &&
             c.AllReduceSum(&sum).ok() && sum[0] == 2.0;
    }));
  }
  for (int r = 0; r < 2; ++r) EXPECT_EQ(ExitStatus(ranks[r]), 0) << "rank " << r;
}

// Ranks whose parameters drifted apart (here: two seeds, no broadcast) are
// found by their digests and all take rank 0's; ranks that agree are left
// as they are.
TEST(DataParallelTest, RanksThatDriftedApartTakeRankZerosParameters) {
  const std::string store = FreshPath("dp-drift-store");
  std::vector<std::string> results;
  std::vector<pid_t> ranks;
  for (int r = 0; r < 2; ++r) {
    results.push_back(FreshPath("dp-drift-rank" + std::to_string(r)));
    ranks.push_back(InChild([&, r] {
      const std::unique_ptr<Collective> collective = JoinRank(r, store);
      if (collective == nullptr) return false;
      MappoAgent agent(kHunters, kObs, kValue, SmallConfig(), r == 0 ? 7 : 99);
      agent.set_collective(collective.get());
      const uint64_t before = agent.ParameterDigest();
      auto drifted = agent.AlignParameters();
      auto again = agent.AlignParameters();
      if (!drifted.ok() || !again.ok()) return false;
      // Lines: the digest before, the digests found, the digest after, how
      // many were found the second time.
      std::ofstream out(results[r]);
      out << before << "\n" << drifted->size() << "\n";
      for (uint64_t d : *drifted) out << d << "\n";
      out << agent.ParameterDigest() << "\n" << again->size() << "\n";
      return true;
    }));
  }
  for (int r = 0; r < 2; ++r) ASSERT_EQ(ExitStatus(ranks[r]), 0) << "rank " << r;
  auto read = [](const std::string& path) {
    std::ifstream in(path);
    std::vector<uint64_t> v;
    for (uint64_t x; in >> x;) v.push_back(x);
    return v;
  };
  const std::vector<uint64_t> zero = read(results[0]), one = read(results[1]);
  ASSERT_EQ(zero.size(), 6u);
  ASSERT_EQ(one.size(), 6u);
  EXPECT_NE(zero[0], one[0]) << "the seeds gave other parameters";
  // Both found both digests, in rank order.
  for (const auto* rank : {&zero, &one}) {
    EXPECT_EQ((*rank)[1], 2u);
    EXPECT_EQ((*rank)[2], zero[0]);
    EXPECT_EQ((*rank)[3], one[0]);
  }
  // Rank 0 kept its parameters, rank 1 took them; then nothing had drifted.
  EXPECT_EQ(zero[4], zero[0]);
  EXPECT_EQ(one[4], zero[0]);
  EXPECT_EQ(zero[5], 0u);
  EXPECT_EQ(one[5], 0u);
}

TEST(DataParallelTest, ConfigurationsThatCannotRunAreNamed) {
  struct Bad {
    CollectiveConfig config;
    std::string flag;
  };
  std::vector<Bad> bad(5);
  bad[0].config.world_size = 0;
  bad[0].flag = "--world-size";
  bad[1].config.world_size = 2;
  bad[1].config.rank = 2;
  bad[1].config.rendezvous = "file:/tmp/x";
  bad[1].flag = "--rank";
  bad[2].config.world_size = 2;
  bad[2].flag = "--rendezvous";
  bad[3].config.gloo_host = "10.1.2.3";
  bad[3].flag = "--gloo-host";
  bad[4].config.store_timeout_s = -1;
  bad[4].flag = "--store-timeout";
  for (const auto& b : bad) {
    const absl::Status s = b.config.Validate();
    EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << b.flag;
    EXPECT_NE(std::string(s.message()).find(b.flag), std::string::npos) << s.message();
  }
}

}  // namespace
}  // namespace auvhunt::learner

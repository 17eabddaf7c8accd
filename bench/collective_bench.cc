// The all-reduce of data-parallel MAPPO (docs/distributed.md) on loopback:
// one minibatch step's gradients (actor + value + log σ of the default
// `mappo` preset, 52 618 float32) averaged between two ranks, this process
// and a forked peer that meet through a c10d::FileStore. The peer runs the
// same fixed number of all-reduces, so the iteration count is fixed too.
#include <benchmark/benchmark.h>
#include <sys/wait.h>
#include <torch/torch.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "learner/collective.h"
#include "learner/collective_torch.h"

namespace auvhunt::learner {
namespace {

constexpr int kIterations = 300, kWarmup = 10;

CollectiveConfig Ranks(int rank, const std::string& store) {
  CollectiveConfig c;
  c.rank = rank;
  c.world_size = 2;
  c.rendezvous = "file:" + store;
  return c;
}

// Gradients the size of `parameters` floats, as one tensor.
std::vector<torch::Tensor> Parameters(int64_t parameters) {
  auto p = torch::zeros({parameters}).set_requires_grad(true);
  p.mutable_grad() = torch::ones({parameters});
  return {p};
}

void BM_AllReduceGradients(benchmark::State& state) {
  const int64_t parameters = state.range(0);
  const std::string store =
      std::filesystem::temp_directory_path() /
      ("auvhunt-bench-store-" + std::to_string(getpid()) + "-" + std::to_string(parameters));
  std::filesystem::remove(store);
  const pid_t peer = fork();
  if (peer == 0) {
    at::set_num_threads(1);
    auto c = Collective::Join(Ranks(1, store));
    if (!c.ok()) std::_Exit(1);
    auto p = Parameters(parameters);
    for (int i = 0; i < kIterations + kWarmup; ++i) {
      if (!AllReduceMeanGradients(c->get(), p).ok()) std::_Exit(1);
    }
    std::_Exit(0);
  }
  auto c = Collective::Join(Ranks(0, store));
  if (!c.ok()) {
    state.SkipWithError(std::string(c.status().message()).c_str());
    return;
  }
  auto p = Parameters(parameters);
  for (int i = 0; i < kWarmup; ++i) (void)AllReduceMeanGradients(c->get(), p);
  for (auto _ : state) {
    if (!AllReduceMeanGradients(c->get(), p).ok()) state.SkipWithError("all-reduce failed");
  }
  state.SetBytesProcessed(state.iterations() * parameters * 4);
  c->reset();
  int status = 0;
  waitpid(peer, &status, 0);
}
// 52 618: the default preset's actor + value + log σ; 4× and 16× for larger
// networks.
BENCHMARK(BM_AllReduceGradients)
    ->Arg(52618)
    ->Arg(4 * 52618)
    ->Arg(16 * 52618)
    ->Iterations(kIterations)
    ->UseRealTime()
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace auvhunt::learner

BENCHMARK_MAIN();

#include <dlfcn.h>
#include <torch/torch.h>

#include <algorithm>
#include <chrono>

#include "learner/cpu_threads.h"
#include "learner/torch_handover.h"

namespace auvhunt::learner {

void SetTorchThreads(int threads) { torch::set_num_threads(threads); }

bool TorchLinked() { return true; }

BlasReport CheckBlas() {
  BlasReport report;
  void* sym = dlsym(RTLD_DEFAULT, "sgemm_");
  Dl_info info;
  if (sym != nullptr && dladdr(sym, &info) != 0 && info.dli_fname != nullptr) {
    report.library = info.dli_fname;
  } else {
    report.library = "(sgemm_ not found: torch's own kernels)";
  }
  torch::NoGradGuard no_grad;
  const auto a = torch::randn({256, 256});
  const auto b = torch::randn({256, 256});
  double best = 1e9;
  for (int i = 0; i < 5; ++i) {
    const auto start = std::chrono::steady_clock::now();
    auto c = torch::mm(a, b);
    (void)c.data_ptr<float>();
    best = std::min(
        best, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  report.gflops = 2.0 * 256 * 256 * 256 / best / 1e9;
  report.slow = report.gflops < 50.0;
  return report;
}

}  // namespace auvhunt::learner

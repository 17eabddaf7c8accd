#include "learner/cpu_threads.h"

#include <dlfcn.h>
#include <torch/torch.h>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include <chrono>

namespace auvhunt::learner {

void ApplyThreadPolicy(const ThreadPolicy& policy) {
  torch::set_num_threads(policy.torch_threads);
  using SetThreads = void (*)(int);
  if (auto fn = reinterpret_cast<SetThreads>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"))) {
    fn(policy.openblas_threads);
  }
#if defined(__GLIBC__)
  if (policy.retain_freed_memory) {
    // Fixed thresholds also switch off glibc's dynamic mmap threshold.
    mallopt(M_MMAP_THRESHOLD, 32 << 20);  // glibc's largest allowed value on 64-bit
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
  }
#endif
}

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

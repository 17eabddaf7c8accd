#include "learner/cpu_threads.h"

#include <dlfcn.h>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace auvhunt::learner {

void ApplyThreadPolicy(const ThreadPolicy& policy) {
  SetTorchThreads(policy.torch_threads);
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

}  // namespace auvhunt::learner

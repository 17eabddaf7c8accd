// One CPU policy for the whole process (torch intra-op threads, OpenBLAS
// threads, how the allocator keeps freed memory) and a start-up check of the
// BLAS that is loaded.
#ifndef AUVHUNT_LEARNER_CPU_THREADS_H_
#define AUVHUNT_LEARNER_CPU_THREADS_H_

#include <string>

namespace auvhunt::learner {

struct ThreadPolicy {
  int torch_threads = 1;     // torch intra-op threads
  int openblas_threads = 1;  // OpenBLAS threads (BENCHMARKS.md: 1 is as fast at h ≤ 128)
  // glibc only: keep freed memory in the heap (no trimming, no mmap below
  // 32 MB). An update frees and reallocates the same large temporaries; with
  // glibc's defaults each time costs fresh zero-filled pages from the kernel
  // (BENCHMARKS.md: the SAC update is about 3× faster with this on).
  bool retain_freed_memory = true;
};

// Applies the policy (torch::set_num_threads, openblas_set_num_threads,
// mallopt).
void ApplyThreadPolicy(const ThreadPolicy& policy);

struct BlasReport {
  std::string library;  // the shared object that provides sgemm_
  double gflops = 0.0;  // one 256×256×256 sgemm through torch::mm, best of 5
  bool slow = false;    // below 50 GFLOP/s
};

// Finds which BLAS is loaded and times a 256³ sgemm (through torch).
BlasReport CheckBlas();

// torch's intra-op threads; a process that has not loaded torch (the
// torch-free `auvhunt`, learner/torch_handover.h) has nothing to set.
void SetTorchThreads(int threads);

}  // namespace auvhunt::learner

#endif  // AUVHUNT_LEARNER_CPU_THREADS_H_

// One CPU-thread policy for the whole process (torch intra-op threads,
// OpenBLAS threads) and a start-up check of the BLAS that is loaded.
#ifndef AUVHUNT_LEARNER_CPU_THREADS_H_
#define AUVHUNT_LEARNER_CPU_THREADS_H_

#include <string>

namespace auvhunt::learner {

struct ThreadPolicy {
  int torch_threads = 1;     // torch intra-op threads
  int openblas_threads = 1;  // OpenBLAS threads (BENCHMARKS.md: 1 is as fast at h ≤ 128)
};

// Applies the policy (torch::set_num_threads, openblas_set_num_threads).
void ApplyThreadPolicy(const ThreadPolicy& policy);

struct BlasReport {
  std::string library;  // the shared object that provides sgemm_
  double gflops = 0.0;  // one 256×256×256 sgemm through torch::mm, best of 5
  bool slow = false;    // below 50 GFLOP/s
};

// Finds which BLAS is loaded and times a 256³ sgemm.
BlasReport CheckBlas();

}  // namespace auvhunt::learner

#endif  // AUVHUNT_LEARNER_CPU_THREADS_H_

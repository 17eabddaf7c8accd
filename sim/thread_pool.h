// A fixed pool of worker threads running index-parallel loops.
#ifndef AUVHUNT_SIM_THREAD_POOL_H_
#define AUVHUNT_SIM_THREAD_POOL_H_

#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace auvhunt::sim {

class ThreadPool {
 public:
  // `num_threads` workers besides the caller (0 = run everything inline).
  explicit ThreadPool(int num_threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  // Calls fn(i) for i in [0, n), spread over the workers and the calling
  // thread; returns when all calls have returned. Not reentrant.
  void ParallelFor(int n, const std::function<void(int)>& fn);

  int num_threads() const { return static_cast<int>(workers_.size()); }

 private:
  void WorkerLoop();

  std::vector<std::thread> workers_;
  std::mutex mu_;
  std::condition_variable work_cv_;
  std::condition_variable done_cv_;
  const std::function<void(int)>* fn_ = nullptr;  // guarded by mu_
  int n_ = 0;                                     // guarded by mu_
  int next_ = 0;                                  // guarded by mu_
  int busy_ = 0;                                  // guarded by mu_
  long generation_ = 0;                           // guarded by mu_
  bool stop_ = false;                             // guarded by mu_
};

}  // namespace auvhunt::sim

#endif  // AUVHUNT_SIM_THREAD_POOL_H_

#include "sim/thread_pool.h"

namespace auvhunt::sim {

ThreadPool::ThreadPool(int num_threads) {
  for (int i = 0; i < num_threads; ++i) workers_.emplace_back([this] { WorkerLoop(); });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  work_cv_.notify_all();
  for (auto& w : workers_) w.join();
}

void ThreadPool::ParallelFor(int n, const std::function<void(int)>& fn) {
  if (workers_.empty() || n <= 1) {
    for (int i = 0; i < n; ++i) fn(i);
    return;
  }
  std::unique_lock<std::mutex> lock(mu_);
  fn_ = &fn;
  n_ = n;
  next_ = 0;
  ++generation_;
  work_cv_.notify_all();
  // The caller works too.
  while (next_ < n_) {
    const int i = next_++;
    ++busy_;
    lock.unlock();
    fn(i);
    lock.lock();
    --busy_;
  }
  done_cv_.wait(lock, [this] { return next_ >= n_ && busy_ == 0; });
  fn_ = nullptr;
}

void ThreadPool::WorkerLoop() {
  long seen = 0;
  std::unique_lock<std::mutex> lock(mu_);
  while (true) {
    work_cv_.wait(lock, [&] { return stop_ || (generation_ != seen && fn_ != nullptr); });
    if (stop_) return;
    seen = generation_;
    while (fn_ != nullptr && next_ < n_) {
      const int i = next_++;
      ++busy_;
      const auto* fn = fn_;
      lock.unlock();
      (*fn)(i);
      lock.lock();
      --busy_;
    }
    if (next_ >= n_ && busy_ == 0) done_cv_.notify_all();
  }
}

}  // namespace auvhunt::sim

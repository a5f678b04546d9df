#include "core/threads.h"

#include <algorithm>
#include <atomic>

namespace dcuprl {
namespace {
std::atomic<int> g_budget{0};
}

void set_thread_budget(int threads) { g_budget = std::max(0, threads); }

int thread_budget() {
  int budget = g_budget.load();
  if (budget > 0) return budget;
  return std::max(1u, std::thread::hardware_concurrency());
}

WorkerPool::WorkerPool(int threads) : threads_(std::max(1, threads)) {
  if (threads_ == 1) return;
  // The calling thread is worker 0; the pool adds threads_ - 1 helpers.
  for (int w = 1; w < threads_; ++w) workers_.emplace_back([this, w] { worker_loop(w); });
}

WorkerPool::~WorkerPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  for (auto& t : workers_) t.join();
}

void WorkerPool::parallel_for(size_t n, const std::function<void(size_t, int)>& fn) {
  if (n == 0) return;
  if (threads_ == 1) {
    for (size_t i = 0; i < n; ++i) fn(i, 0);
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    job_ = &fn;
    job_size_ = n;
    next_index_ = 0;
    finished_ = 0;
    error_ = nullptr;
    ++generation_;
  }
  wake_.notify_all();
  // Worker 0 is this thread.
  for (;;) {
    size_t index;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (next_index_ >= job_size_) break;
      index = next_index_++;
    }
    try {
      fn(index, 0);
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!error_) error_ = std::current_exception();
    }
    std::lock_guard<std::mutex> lock(mutex_);
    ++finished_;
  }
  std::unique_lock<std::mutex> lock(mutex_);
  done_.wait(lock, [&] { return finished_ == job_size_; });
  job_ = nullptr;
  if (error_) std::rethrow_exception(error_);
}

void WorkerPool::worker_loop(int worker) {
  uint64_t seen = 0;
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    wake_.wait(lock, [&] { return stopping_ || (job_ && generation_ != seen && next_index_ < job_size_); });
    if (stopping_) return;
    while (job_ && next_index_ < job_size_) {
      size_t index = next_index_++;
      const auto* fn = job_;
      lock.unlock();
      try {
        (*fn)(index, worker);
      } catch (...) {
        lock.lock();
        if (!error_) error_ = std::current_exception();
        lock.unlock();
      }
      lock.lock();
      if (++finished_ == job_size_) done_.notify_all();
    }
    seen = generation_;
  }
}

}  // namespace dcuprl

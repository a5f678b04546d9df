// One thread budget for the whole process (`--threads`), and a fixed pool that spends it. Work given to
// the pool is split by index, never by timing, so results do not depend on scheduling.
#pragma once
#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace dcuprl {

// The process-wide budget: 0 means "all cores". Set once from `--threads` before any pool is made.
void set_thread_budget(int threads);
int thread_budget();

class WorkerPool {
 public:
  explicit WorkerPool(int threads);  // threads <= 1 runs everything on the calling thread
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  int size() const { return threads_; }
  // Calls fn(index, worker) for index in [0, n); worker in [0, size()). Blocks until all are done;
  // rethrows the first exception.
  void parallel_for(size_t n, const std::function<void(size_t index, int worker)>& fn);

 private:
  void worker_loop(int worker);

  int threads_;
  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  const std::function<void(size_t, int)>* job_ = nullptr;
  size_t job_size_ = 0, next_index_ = 0, finished_ = 0;
  uint64_t generation_ = 0;
  bool stopping_ = false;
  std::exception_ptr error_;
};

}  // namespace dcuprl

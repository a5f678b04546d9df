// One thread budget for the whole process (`--threads`), a fixed pool that spends it, and an ordered
// producer that spends it ahead of a sequential consumer. Work is split by index, never by timing, so
// results do not depend on scheduling.
#pragma once
#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <functional>
#include <map>
#include <mutex>
#include <thread>
#include <utility>
#include <vector>

#include "core/signals.h"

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

// Produces items 0, 1, ..., count - 1 on `threads` worker threads and hands them to one consumer in that
// order, whatever order they finish in. At most `max_ahead` items are in flight or finished but not yet
// taken (a worker starts item p only once p < taken + max_ahead), which bounds the memory they hold.
// produce(p) runs on the workers, several at once: it must be safe to call concurrently. One thread calls
// next(). threads and max_ahead below 1 count as 1; stop_where (a literal) must outlive the producer.
//
// Errors: the first exception a produce call throws is rethrown by the next next() (even if earlier items
// are ready: the run is failing), and workers start nothing more. A stop request (core/signals.h) makes the
// workers start nothing more and next() throw Interrupted naming `stop_where` when its item is not ready.
// The destructor lets the workers finish the items they are producing and joins them; items not taken are
// dropped.
template <typename T>
class OrderedProducer {
 public:
  OrderedProducer(size_t count, int threads, size_t max_ahead, std::function<T(size_t position)> produce,
                  const char* stop_where)
      : count_(count), max_ahead_(std::max<size_t>(1, max_ahead)), produce_(std::move(produce)), stop_where_(stop_where) {
    for (int w = 0; w < std::max(1, threads); ++w) workers_.emplace_back([this] { work(); });
  }
  ~OrderedProducer() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      abort_ = true;
    }
    changed_.notify_all();
    for (auto& t : workers_) t.join();
  }
  OrderedProducer(const OrderedProducer&) = delete;
  OrderedProducer& operator=(const OrderedProducer&) = delete;

  // The next item in order (0 on the first call); at most `count` calls.
  T next() {
    std::unique_lock<std::mutex> lock(mutex_);
    const size_t position = taken_;
    for (;;) {
      if (error_) std::rethrow_exception(error_);
      auto it = done_.find(position);
      if (it != done_.end()) {
        T item = std::move(it->second);
        done_.erase(it);
        taken_ = position + 1;
        changed_.notify_all();
        return item;
      }
      if (stop_requested()) throw_if_stop_requested(stop_where_);
      // Polled: a stop request comes from a signal handler, which cannot notify.
      changed_.wait_for(lock, std::chrono::milliseconds(100));
    }
  }

 private:
  void work() {
    for (;;) {
      size_t position;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        changed_.wait(lock, [&] { return abort_ || error_ || next_ >= count_ || next_ < taken_ + max_ahead_; });
        if (abort_ || error_ || next_ >= count_ || stop_requested()) return;
        position = next_++;
      }
      try {
        T item = produce_(position);
        std::lock_guard<std::mutex> lock(mutex_);
        done_.emplace(position, std::move(item));
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex_);
        if (!error_) error_ = std::current_exception();
      }
      changed_.notify_all();
    }
  }

  const size_t count_, max_ahead_;
  const std::function<T(size_t)> produce_;
  const char* stop_where_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::map<size_t, T> done_;     // finished, not yet taken
  size_t next_ = 0, taken_ = 0;  // the next position to start; the positions taken
  bool abort_ = false;
  std::exception_ptr error_;
  std::vector<std::thread> workers_;  // last: started once the rest is set up
};

}  // namespace dcuprl

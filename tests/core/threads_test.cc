#include "core/threads.h"

#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>

using namespace dcuprl;

TEST(WorkerPool, VisitsEveryIndexOnceAcrossRepeatedJobs) {
  WorkerPool pool(3);
  for (int round = 0; round < 50; ++round) {
    std::vector<std::atomic<int>> hits(257);
    pool.parallel_for(hits.size(), [&](size_t i, int worker) {
      ASSERT_GE(worker, 0);
      ASSERT_LT(worker, 3);
      hits[i]++;
    });
    for (auto& h : hits) ASSERT_EQ(h.load(), 1);
  }
}

TEST(WorkerPool, RethrowsWorkerExceptions) {
  WorkerPool pool(2);
  EXPECT_THROW(pool.parallel_for(10, [](size_t i, int) {
    if (i == 7) throw std::runtime_error("boom");
  }),
               std::runtime_error);
  std::atomic<int> n{0};
  pool.parallel_for(5, [&](size_t, int) { n++; });  // still usable
  EXPECT_EQ(n.load(), 5);
}

TEST(ThreadBudget, ZeroMeansAllCores) {
  set_thread_budget(3);
  EXPECT_EQ(thread_budget(), 3);
  set_thread_budget(0);
  EXPECT_GE(thread_budget(), 1);
}

#include "core/threads.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <thread>

#include "core/error.h"
#include "core/signals.h"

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

TEST(OrderedProducer, HandsItemsOverInOrderWhateverOrderTheyFinishIn) {
  const size_t count = 200;
  OrderedProducer<size_t> producer(count, 4, 8, [](size_t p) {
    // Later items often finish first: a consumer taking them as they finish would see them out of order.
    std::this_thread::sleep_for(std::chrono::microseconds((count - p) % 7 * 100));
    return p * p;
  }, "test");
  for (size_t p = 0; p < count; ++p) ASSERT_EQ(producer.next(), p * p);
}

TEST(OrderedProducer, NeverRunsMoreThanMaxAheadOfTheConsumer) {
  const size_t count = 60, max_ahead = 3;
  std::atomic<size_t> calls{0};  // next() calls made so far, counted before each call
  std::atomic<size_t> worst_lead{0}, violations{0};
  OrderedProducer<int> producer(count, 4, max_ahead, [&](size_t p) {
    // Item p may start only once p < taken + max_ahead, and taken <= calls.
    const size_t lead = p + 1 - std::min(p + 1, calls.load());
    if (p >= calls.load() + max_ahead) violations++;
    size_t seen = worst_lead.load();
    while (lead > seen && !worst_lead.compare_exchange_weak(seen, lead)) {
    }
    return static_cast<int>(p);
  }, "test");
  for (size_t p = 0; p < count; ++p) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));  // a slow consumer: the workers wait on it
    calls++;
    ASSERT_EQ(producer.next(), static_cast<int>(p));
  }
  EXPECT_EQ(violations.load(), 0u);
  EXPECT_LE(worst_lead.load(), max_ahead);
}

TEST(OrderedProducer, RethrowsAProduceErrorAndNeverHandsOverTheFailedItem) {
  OrderedProducer<int> producer(20, 3, 4, [](size_t p) -> int {
    if (p == 5) throw std::runtime_error("item 5 failed");
    return static_cast<int>(p);
  }, "test");
  size_t taken = 0;
  try {
    for (; taken < 20; ++taken) ASSERT_EQ(producer.next(), static_cast<int>(taken));
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "item 5 failed");
  }
  EXPECT_LE(taken, 5u);  // item 5 and those after it are never handed over
}

TEST(OrderedProducer, DestroyedEarlyItJoinsItsWorkers) {
  std::atomic<int> produced{0};
  {
    OrderedProducer<int> producer(1000, 3, 6, [&](size_t p) {
      produced++;
      return static_cast<int>(p);
    }, "test");
    EXPECT_EQ(producer.next(), 0);
  }
  const int after = produced.load();
  EXPECT_LE(after, 1 + 6);  // the one taken plus at most max_ahead in flight
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_EQ(produced.load(), after);  // nothing runs on after the destructor
}

TEST(OrderedProducerDeathTest, AStopRequestEndsTheWaitWithInterrupted) {
  // In a child process: the stop flag is process-wide and sticky.
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(
      {
        OrderedProducer<int> producer(10, 2, 2, [](size_t p) -> int {
          if (p == 1) request_stop();
          if (p >= 1) std::this_thread::sleep_for(std::chrono::milliseconds(50));
          return static_cast<int>(p);
        }, "the test");
        int status = 3;
        try {
          for (int p = 0; p < 10; ++p) producer.next();
          status = 1;
        } catch (const Interrupted& e) {
          status = std::string(e.what()).find("the test") != std::string::npos ? 0 : 2;
        }
        std::exit(status);
      },
      ::testing::ExitedWithCode(0), "");
}

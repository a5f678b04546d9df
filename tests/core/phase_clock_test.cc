#include "core/phase_clock.h"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

namespace dcuprl {
namespace {

TEST(PhaseClock, SumsEachPhaseAndSharesTheTotalInTheOrderThePhasesFirstRan) {
  PhaseClock clock;
  clock.add("updates", 6.0);
  clock.add("acting", 1.5);
  clock.add("updates", 2.0);
  clock.add("evaluations", 0.5);
  EXPECT_DOUBLE_EQ(clock.seconds("updates"), 8.0);
  EXPECT_DOUBLE_EQ(clock.seconds("checkpoints"), 0.0);
  EXPECT_DOUBLE_EQ(clock.total_seconds(), 10.0);
  EXPECT_EQ(clock.summary(), "updates 8.0 s (80 %), acting 1.5 s (15 %), evaluations 0.5 s (5 %)");
}

TEST(PhaseClock, TimeRunsTheWorkOnceAndAddsItsWallTime) {
  PhaseClock clock;
  int runs = 0;
  // A sleep lasts at least what it asks: the clock must count both (a lower bound, not a speed).
  const auto nap = [&] {
    ++runs;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  };
  clock.time("work", nap);
  clock.time("work", nap);
  EXPECT_EQ(runs, 2);
  EXPECT_GE(clock.seconds("work"), 0.040);
  EXPECT_EQ(clock.summary().rfind("work ", 0), 0u) << clock.summary();
  EXPECT_EQ(PhaseClock().summary(), "");
}

}  // namespace
}  // namespace dcuprl

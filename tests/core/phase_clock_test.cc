#include "core/phase_clock.h"

#include <gtest/gtest.h>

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
  clock.time("work", [&] { ++runs; });
  clock.time("work", [&] { ++runs; });
  EXPECT_EQ(runs, 2);
  EXPECT_GE(clock.seconds("work"), 0.0);
  EXPECT_EQ(clock.summary().rfind("work ", 0), 0u) << clock.summary();
  EXPECT_EQ(PhaseClock().summary(), "");
}

}  // namespace
}  // namespace dcuprl

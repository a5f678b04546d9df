// Wilson intervals, success/crash counting and moving averages against hand-computed values.
#include <gtest/gtest.h>

#include "evaluate/statistics.h"

using namespace dcuprl;

TEST(Wilson, MatchesHandComputedIntervals) {
  // p = 0.8, n = 10, z = 1.96: centre (0.8 + 0.19208) / 1.38416, half 1.96 sqrt(0.016 + 0.009604) / 1.38416.
  Interval a = wilson_interval(8, 10);
  EXPECT_NEAR(a.lo, 0.4902, 1e-4);
  EXPECT_NEAR(a.hi, 0.9433, 1e-4);
  Interval none = wilson_interval(0, 10);  // centre = half = 0.19208 / 1.38416
  EXPECT_DOUBLE_EQ(none.lo, 0.0);
  EXPECT_NEAR(none.hi, 0.2775, 1e-4);
  Interval all = wilson_interval(10, 10);
  EXPECT_NEAR(all.lo, 0.7225, 1e-4);
  EXPECT_DOUBLE_EQ(all.hi, 1.0);
  Interval half = wilson_interval(500, 1000);  // half width 1.96 sqrt(0.00025 + 9.604e-7) / 1.0038416
  EXPECT_NEAR(half.lo, 0.4691, 1e-4);
  EXPECT_NEAR(half.hi, 0.5309, 1e-4);
  Interval empty = wilson_interval(0, 0);
  EXPECT_EQ(empty.lo, 0.0);
  EXPECT_EQ(empty.hi, 1.0);
}

TEST(Summarize, CountsSuccessesCrashesAndMotion) {
  auto ep = [](bool crashed, int64_t steps, double path) {
    EpisodeOutcome o;
    o.crashed = crashed;
    o.success = !crashed;
    o.steps = steps;
    o.path_length_m = path;
    o.episode_return = crashed ? 0.01 * static_cast<double>(steps - 1) - 1 : 0.01 * static_cast<double>(steps);
    return o;
  };
  // Three successes of 100 steps (one moving: 12 m), two crashes.
  const std::vector<EpisodeOutcome> e = {ep(false, 100, 12.0), ep(false, 100, 2.0), ep(false, 100, 0.0),
                                         ep(true, 10, 0.4), ep(true, 50, 3.0)};
  const EvalStats s = summarize(e, 0.2);
  EXPECT_EQ(s.episodes, 5);
  EXPECT_EQ(s.successes, 3);
  EXPECT_EQ(s.crashes, 2);
  EXPECT_EQ(s.moving_successes, 1);
  EXPECT_EQ(s.steps, 360);
  EXPECT_DOUBLE_EQ(s.success_rate, 0.6);
  EXPECT_DOUBLE_EQ(s.crash_rate, 0.4);
  EXPECT_DOUBLE_EQ(s.mean_path_m, 17.4 / 5);
  // Per-episode speeds 12/20, 2/20, 0, 0.4/2, 3/10 m/s.
  EXPECT_NEAR(s.mean_speed_m_s, (0.6 + 0.1 + 0 + 0.2 + 0.3) / 5, 1e-12);
  EXPECT_FALSE(s.hovering);
  EXPECT_NEAR(s.success_ci.lo, wilson_interval(3, 5).lo, 1e-15);
  // Moving success 1 of 5: p = 0.2, centre (0.2 + 0.38416) / 1.76832, half 1.96 sqrt(0.032 + 0.038416) / 1.76832.
  EXPECT_DOUBLE_EQ(s.moving_success_rate, 0.2);
  EXPECT_NEAR(s.moving_success_ci.lo, 0.0362, 1e-4);
  EXPECT_NEAR(s.moving_success_ci.hi, 0.6245, 1e-4);
  const EvalStats still = summarize({ep(false, 100, 0.5)}, 0.2);  // 0.025 m/s
  EXPECT_TRUE(still.hovering);
  EXPECT_EQ(still.moving_successes, 0);
}

TEST(MovingAverage, TrailingWindow) {
  const std::vector<double> v = moving_average({1, 2, 3, 4, 5}, 2);
  const std::vector<double> want = {1, 1.5, 2.5, 3.5, 4.5};
  ASSERT_EQ(v.size(), want.size());
  for (size_t i = 0; i < v.size(); ++i) EXPECT_DOUBLE_EQ(v[i], want[i]);
}

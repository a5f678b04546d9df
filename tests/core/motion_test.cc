// Camera motion between frames against hand-computed poses, and the snippet selection's verdicts.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/motion.h"

using namespace dcuprl;

namespace {

// x y z and a yaw about +z (a body that flies level).
std::array<double, 7> pose(double x, double y, double z, double yaw) {
  return {x, y, z, std::cos(yaw / 2), 0, 0, std::sin(yaw / 2)};
}

}  // namespace

TEST(Motion, RelativeMotionOfAKnownTranslationAndTurn) {
  const auto a = pose(1, 2, 2, 0.3), b = pose(1.3, 2.4, 2, 0.3 + 0.05);
  const FrameMotion m = relative_motion(a.data(), b.data());
  EXPECT_NEAR(m.translation_m, 0.5, 1e-12);  // 0.3, 0.4 -> 0.5
  EXPECT_NEAR(m.rotation_rad, 0.05, 1e-9);
  // The sign of the quaternion does not matter (q and -q are the same rotation).
  std::array<double, 7> flipped = b;
  for (int i = 3; i < 7; ++i) flipped[static_cast<size_t>(i)] = -flipped[static_cast<size_t>(i)];
  EXPECT_NEAR(relative_motion(a.data(), flipped.data()).rotation_rad, 0.05, 1e-9);
  // A tilt about another axis counts by its angle too.
  const std::array<double, 7> roll = {1, 2, 2, std::cos(0.1), std::sin(0.1), 0, 0};
  EXPECT_NEAR(relative_motion(pose(1, 2, 2, 0).data(), roll.data()).rotation_rad, 0.2, 1e-9);
}

TEST(Motion, RotationToParallaxRatio) {
  // 0.05 rad at fx = 80 moves the image 4 px; 0.5 m at a median depth of 4 m gives 10 px of parallax.
  EXPECT_NEAR(rotation_to_parallax({0.5, 0.05}, 4.0), 0.4, 1e-12);
  EXPECT_EQ(rotation_to_parallax({0.0, 0.1}, 4.0), std::numeric_limits<double>::infinity());
  EXPECT_EQ(rotation_to_parallax({0.0, 0.0}, 4.0), 0.0);
}

TEST(Motion, PercentilesByNearestRank) {
  std::vector<double> v;
  for (int i = 10; i >= 1; --i) v.push_back(i);
  const Percentiles p = percentiles(v);
  EXPECT_EQ(p.count, 10);
  EXPECT_DOUBLE_EQ(p.p10, 1);
  EXPECT_DOUBLE_EQ(p.median, 5);
  EXPECT_DOUBLE_EQ(p.p90, 9);
  EXPECT_EQ(percentiles({}).count, 0);
}

TEST(Motion, SnippetSelectionDropsStaticAndFastTurningSnippets) {
  const SnippetSelection sel{0.05, 0.1};
  EXPECT_EQ(judge_snippet(sel, {0.3, 0.02}, {0.28, 0.03}), SnippetVerdict::keep);
  EXPECT_EQ(judge_snippet(sel, {0.01, 0.0}, {0.3, 0.0}), SnippetVerdict::static_motion);   // one pair at rest
  EXPECT_EQ(judge_snippet(sel, {0.3, 0.02}, {0.3, 0.35}), SnippetVerdict::fast_rotation);  // one pair spins
  EXPECT_EQ(judge_snippet({}, {0.0, 1.0}, {0.0, 1.0}), SnippetVerdict::keep);               // bounds off
}

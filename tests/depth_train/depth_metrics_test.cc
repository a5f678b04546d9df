#include "depth_train/depth_metrics.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace dcuprl;

TEST(DepthMetrics, MatchHandComputedValues) {
  // Valid ground truth 1, 2, 4 (the 100 m pixel is sky); prediction 2 everywhere.
  const float gt[4] = {1, 2, 4, 100}, pred[4] = {2, 2, 2, 5};
  DepthErrorAccumulator fixed(DepthScaling::fixed, 1.0, 100.0);
  fixed.add(gt, pred, 4);
  const DepthErrors e = fixed.mean();
  EXPECT_EQ(e.images, 1);
  EXPECT_NEAR(e.abs_rel, (1.0 + 0.0 + 0.5) / 3, 1e-12);
  EXPECT_NEAR(e.sq_rel, (1.0 + 0.0 + 1.0) / 3, 1e-12);
  EXPECT_NEAR(e.rmse, std::sqrt(5.0 / 3), 1e-12);
  EXPECT_NEAR(e.rmse_log, std::log(2.0) * std::sqrt(2.0 / 3), 1e-12);
  EXPECT_NEAR(e.a1, 1.0 / 3, 1e-12);  // ratios 2, 1, 2
  EXPECT_NEAR(e.a2, 1.0 / 3, 1e-12);  // 2 > 1.5625
  EXPECT_NEAR(e.a3, 1.0 / 3, 1e-12);  // 2 > 1.953
}

TEST(DepthMetrics, MedianScalingRemovesAGlobalScale) {
  const float gt[3] = {1, 2, 4}, pred[3] = {4, 4, 4};  // medians 2 and 4: scaled by 0.5 to 2, 2, 2
  DepthErrorAccumulator median(DepthScaling::median, 1.0, 100.0);
  median.add(gt, pred, 3);
  EXPECT_NEAR(median.mean().abs_rel, 0.5, 1e-12);
  // A prediction that is exact up to scale scores perfectly.
  const float scaled[3] = {3, 6, 12};
  DepthErrorAccumulator exact(DepthScaling::median, 1.0, 100.0);
  exact.add(gt, scaled, 3);
  EXPECT_NEAR(exact.mean().abs_rel, 0.0, 1e-12);
  EXPECT_NEAR(exact.mean().a1, 1.0, 1e-12);
}

TEST(DepthMetrics, AveragesOverImagesAndSkipsImagesWithoutValidPixels) {
  const float gt_a[2] = {2, 2}, pred_a[2] = {2, 2};   // abs_rel 0
  const float gt_b[2] = {2, 2}, pred_b[2] = {3, 3};   // abs_rel 0.5
  const float sky[2] = {100, 100}, any[2] = {1, 1};
  DepthErrorAccumulator acc(DepthScaling::fixed, 1.0, 100.0);
  acc.add(gt_a, pred_a, 2);
  acc.add(gt_b, pred_b, 2);
  acc.add(sky, any, 2);
  EXPECT_EQ(acc.mean().images, 2);
  EXPECT_NEAR(acc.mean().abs_rel, 0.25, 1e-12);
  // The 5 m range keeps only nearer pixels.
  const float gt_c[2] = {2, 8}, pred_c[2] = {2, 1};
  DepthErrorAccumulator near(DepthScaling::fixed, 1.0, 5.0);
  near.add(gt_c, pred_c, 2);
  EXPECT_NEAR(near.mean().abs_rel, 0.0, 1e-12);
}

TEST(DepthMetrics, ScaleCalibrationIsTheMedianOfPerFrameMedians) {
  const std::vector<std::vector<float>> gt = {{2, 2, 2}, {3, 3, 3}, {10, 10, 100}};
  const std::vector<std::vector<float>> pred = {{1, 1, 1}, {1, 1, 1}, {1, 1, 1}};
  // Per-frame medians of gt / pred: 2, 3, 10 (the sky pixel is ignored); their median is 3.
  EXPECT_DOUBLE_EQ(calibrate_metric_scale(gt, pred, 100.0), 3.0);
}

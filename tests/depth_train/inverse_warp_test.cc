// Inverse warping: zero motion, the pose-vector round trip, and simulator frames aligned by their true depth and pose.
#include "depth_train/inverse_warp.h"

#include <gtest/gtest.h>

#include "camera_frames.h"
#include "collect/world.h"
#include "depth_train/losses.h"

using namespace dcuprl;
using namespace dcuprl::testing;

TEST(InverseWarp, ZeroMotionReproducesTheImageForAnyDepth) {
  torch::manual_seed(0);
  const torch::Tensor image = torch::rand({2, 3, 12, 16});
  const torch::Tensor depth = torch::rand({2, 1, 12, 16}) * 10 + 0.5;
  const WarpResult r = inverse_warp(image, depth, depth, torch::zeros({2, 6}), intrinsics(8, 8, 6, 2));
  EXPECT_LT((r.warped - image).abs().max().item<float>(), 1e-5);
  EXPECT_EQ(r.valid.min().item<float>(), 1.0f);
  EXPECT_LT((r.computed_depth - depth).abs().max().item<float>(), 1e-4);
  EXPECT_LT((r.projected_depth - depth).abs().max().item<float>(), 1e-4);
}

TEST(InverseWarp, PoseVectorRoundTripsThroughTheMatrix) {
  const Eigen::Isometry3d T = Eigen::Translation3d(0.3, -0.2, 0.5) *
                              Eigen::AngleAxisd(0.2, Eigen::Vector3d(0.3, 1.0, -0.4).normalized());
  const auto v = pose_vec_from_transform(T);
  const torch::Tensor pose = torch::tensor({v[0], v[1], v[2], v[3], v[4], v[5]}, torch::kDouble).view({1, 6});
  const torch::Tensor Rt = pose_vec_to_mat(pose);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(Rt[0][i][j].item<double>(), T.linear()(i, j), 1e-12);
    EXPECT_NEAR(Rt[0][i][3].item<double>(), T.translation()(i), 1e-12);
  }
}

TEST(InverseWarp, GroundTruthDepthAndPoseAlignSimulatorFrames) {
  // Two frames of stage1 30 cm and 6 degrees apart: warping the reference with the rendered depth and the
  // true T_ref<-tgt must explain the target far better than the unwarped reference (checks intrinsics,
  // pose convention and sampling end to end).
  auto world = World::load("stage1");
  const VehicleState tgt_state{2.8, -3.4, 2.0, 2.6}, ref_state = integrate(tgt_state, {1.0, 0.4, 0.3}, 0.3);
  const RenderedFrame tgt = render(*world, tgt_state), ref = render(*world, ref_state);
  const Eigen::Isometry3d T_ref_tgt = world_from_camera(ref_state).inverse() * world_from_camera(tgt_state);
  const auto v = pose_vec_from_transform(T_ref_tgt);
  const torch::Tensor pose = torch::tensor({v[0], v[1], v[2], v[3], v[4], v[5]}, torch::kFloat).view({1, 6});
  const PinholeCamera& cam = world->camera();
  const torch::Tensor K = intrinsics(cam.fx, cam.cx, cam.cy);
  const WarpResult r = inverse_warp(ref.rgb, tgt.depth, ref.depth, pose, K);
  const torch::Tensor valid = r.valid * (tgt.depth < 99).to(torch::kFloat);
  ASSERT_GT(valid.mean().item<float>(), 0.5f);
  const double warped_error = mean_on_mask((tgt.rgb - r.warped).abs(), valid, 0).item<double>();
  const double unwarped_error = mean_on_mask((tgt.rgb - ref.rgb).abs(), valid, 0).item<double>();
  EXPECT_LT(warped_error, 0.35 * unwarped_error) << warped_error << " vs " << unwarped_error;
  // Geometry: the reference depth sampled at the projections agrees with the transformed depth.
  const double depth_gap = mean_on_mask(((r.computed_depth - r.projected_depth).abs() /
                                         (r.computed_depth + r.projected_depth)), valid, 0).item<double>();
  EXPECT_LT(depth_gap, 0.01);
}

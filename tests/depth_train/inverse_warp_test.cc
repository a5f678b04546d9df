#include "depth_train/inverse_warp.h"

#include <gtest/gtest.h>

#include "collect/world.h"
#include "depth_train/losses.h"

using namespace dcuprl;

namespace {

torch::Tensor intrinsics(double fx, double cx, double cy, int64_t batch = 1) {
  return torch::tensor({fx, 0.0, cx, 0.0, fx, cy, 0.0, 0.0, 1.0}, torch::kFloat).view({1, 3, 3}).repeat({batch, 1, 1});
}

struct RenderedFrame {
  torch::Tensor rgb;    // [1,3,H,W] in 0..1
  torch::Tensor depth;  // [1,1,H,W]
};

RenderedFrame render(const World& world, const VehicleState& s) {
  const PinholeCamera& cam = world.camera();
  std::vector<uint8_t> rgb(static_cast<size_t>(cam.width) * cam.height * 3);
  std::vector<float> depth(static_cast<size_t>(cam.width) * cam.height);
  world.render(s, rgb.data(), depth.data());
  RenderedFrame f;
  f.rgb = torch::from_blob(rgb.data(), {1, cam.height, cam.width, 3}, torch::kByte).permute({0, 3, 1, 2}).to(torch::kFloat) / 255.0;
  f.depth = torch::from_blob(depth.data(), {1, 1, cam.height, cam.width}, torch::kFloat).clone();
  return f;
}

}  // namespace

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

TEST(Objective, PrefersTheTrueDepthToAFarConstantUnderRotation) {
  // A stage1 snippet with the motion of collect's random flight between frames 4 apart (0.4 m forward,
  // 0.1 m sideways, 0.3 rad of yaw each way). With the true poses, SC-SfMLearner's loss must be lower for the
  // rendered depth than for a constant far depth (which explains the rotation but not the parallax), or
  // self-supervised training has no reason to leave the far solution.
  auto world = World::load("stage1");
  const VehicleState tgt_state{2.6, -3.6, 2.0, 2.4};
  const VehicleState prev = integrate(tgt_state, {-0.5, -0.125, -0.375}, 0.8), next = integrate(tgt_state, {0.5, 0.125, 0.375}, 0.8);
  const RenderedFrame tgt = render(*world, tgt_state), a = render(*world, prev), b = render(*world, next);
  auto pose_of = [&](const VehicleState& ref, const VehicleState& target) {
    const auto v = pose_vec_from_transform(world_from_camera(ref).inverse() * world_from_camera(target));
    return torch::tensor({v[0], v[1], v[2], v[3], v[4], v[5]}, torch::kFloat).view({1, 6});
  };
  const std::vector<torch::Tensor> poses = {pose_of(prev, tgt_state), pose_of(next, tgt_state)};
  const std::vector<torch::Tensor> poses_inv = {pose_of(tgt_state, prev), pose_of(tgt_state, next)};
  const PinholeCamera& cam = world->camera();
  const torch::Tensor K = intrinsics(cam.fx, cam.cx, cam.cy);
  auto norm = [](const torch::Tensor& x) { return (x - 0.45) / 0.225; };
  auto loss_with = [&](const torch::Tensor& dt, const torch::Tensor& da, const torch::Tensor& db) {
    return snippet_loss(norm(tgt.rgb), {norm(a.rgb), norm(b.rgb)}, {dt}, {{da}, {db}}, poses, poses_inv, K, LossWeights());
  };
  const SnippetLoss truth = loss_with(tgt.depth, a.depth, b.depth);
  const torch::Tensor far = torch::full_like(tgt.depth, 50.0f);
  const SnippetLoss constant = loss_with(far, far, far);
  std::printf("true depth: total %.4f photometric %.4f geometry %.4f smoothness %.4f\n", truth.total.item<float>(),
              truth.photometric.item<float>(), truth.geometry.item<float>(), truth.smoothness.item<float>());
  std::printf("far constant: total %.4f photometric %.4f geometry %.4f smoothness %.4f\n", constant.total.item<float>(),
              constant.photometric.item<float>(), constant.geometry.item<float>(), constant.smoothness.item<float>());
  EXPECT_LT(truth.photometric.item<float>(), constant.photometric.item<float>());
  EXPECT_LT(truth.total.item<float>(), constant.total.item<float>());
}

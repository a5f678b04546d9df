// SC-SfMLearner's loss terms against hand computation, and the whole snippet loss on rendered stage1 frames.
#include "depth_train/losses.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "camera_frames.h"
#include "collect/world.h"
#include "depth_train/inverse_warp.h"

using namespace dcuprl;
using namespace dcuprl::testing;

TEST(Ssim, OfAnImageWithItselfIsOne) {
  torch::manual_seed(1);
  const torch::Tensor x = torch::rand({1, 3, 10, 12});
  EXPECT_LT(ssim_loss_map(x, x).abs().max().item<float>(), 1e-6);
}

TEST(Ssim, MatchesTheHandComputedValueForConstantImages) {
  // Constant images a and b: mu = a, b and sigma = 0, so SSIM = (2ab + C1) / (a^2 + b^2 + C1).
  const double a = 0.3, b = 0.7, C1 = 1e-4;
  const double expected = (1 - (2 * a * b + C1) / (a * a + b * b + C1)) / 2;
  const torch::Tensor loss = ssim_loss_map(torch::full({1, 1, 5, 5}, a), torch::full({1, 1, 5, 5}, b));
  EXPECT_NEAR(loss.mean().item<double>(), expected, 1e-5);  // float32: pool(x^2) - mu^2 is not exactly 0
}

TEST(MaskedMean, HandComputedAndEmptyMask) {
  const torch::Tensor value = torch::tensor({1.0f, 2.0f, 3.0f, 4.0f}).view({1, 1, 2, 2});
  const torch::Tensor mask = torch::tensor({1.0f, 0.0f, 1.0f, 0.0f}).view({1, 1, 2, 2});
  EXPECT_FLOAT_EQ(mean_on_mask(value, mask, 0.0).item<float>(), 2.0f);  // (1 + 3) / 2
  EXPECT_FLOAT_EQ(mean_on_mask(value, torch::zeros_like(mask), 0.0).item<float>(), 0.0f);
}

TEST(Smoothness, ZeroForConstantDepthAndHandComputedForARamp) {
  const torch::Tensor image = torch::zeros({1, 3, 2, 3});
  EXPECT_FLOAT_EQ(smoothness_loss(torch::full({1, 1, 2, 3}, 4.0f), image).item<float>(), 0.0f);
  // Depth [1 2 3] in both rows: mean 2, normalised [0.5 1 1.5]; x-gradients 0.5 each, y-gradients 0; flat image.
  const torch::Tensor depth = torch::tensor({1.0f, 2.0f, 3.0f, 1.0f, 2.0f, 3.0f}).view({1, 1, 2, 3});
  EXPECT_NEAR(smoothness_loss(depth, image).item<float>(), 0.5, 1e-6);
  // An image edge where the depth changes discounts the gradient by exp(-mean |dI|).
  torch::Tensor edged = torch::zeros({1, 3, 2, 3});
  edged.slice(3, 1).fill_(1.0);
  EXPECT_NEAR(smoothness_loss(depth, edged).item<float>(), 0.5 * (std::exp(-1.0) + 1.0) / 2, 1e-6);
}

TEST(Smoothness, TheSnippetSumsTargetAndBothReferencesLikeTheReference) {
  // SC-SfMLearner's compute_smooth_loss: target ramp 0.5 (above) + a flat reference 0 + a steeper one.
  const torch::Tensor image = torch::zeros({1, 3, 2, 3});
  const torch::Tensor ramp = torch::tensor({1.0f, 2.0f, 3.0f, 1.0f, 2.0f, 3.0f}).view({1, 1, 2, 3});
  const torch::Tensor flat = torch::full({1, 1, 2, 3}, 4.0f);
  const torch::Tensor steep = torch::tensor({1.0f, 1.0f, 4.0f, 1.0f, 1.0f, 4.0f}).view({1, 1, 2, 3});
  // steep: mean 2, normalised [0.5 0.5 2]: x-gradients 0 and 1.5, mean 0.75.
  const SnippetLoss loss = snippet_loss(image, {image, image}, {ramp}, {{flat}, {steep}}, {torch::zeros({1, 6}), torch::zeros({1, 6})},
                                        {torch::zeros({1, 6}), torch::zeros({1, 6})}, intrinsics(2, 1.5, 1), LossWeights{});
  EXPECT_NEAR(loss.smoothness.item<float>(), 0.5 + 0.0 + 0.75, 1e-5);
}

TEST(Supervision, LogDepthL1IgnoresFarAndNonFiniteLabels) {
  const torch::Tensor depth = torch::tensor({1.f, 2.f, 4.f, 3.f}).reshape({1, 1, 1, 4});
  const torch::Tensor gt = torch::tensor({1.f, 4.f, 100.f, std::nanf("")}).reshape({1, 1, 1, 4});
  // Labelled pixels: |log 1 - log 1| = 0 and |log 2 - log 4| = log 2; the far and the NaN pixels carry none.
  EXPECT_NEAR(log_depth_l1(depth, gt, 100.0).item<float>(), std::log(2.0) / 2, 1e-6);
  EXPECT_NEAR(log_depth_l1(depth, depth, 100.0).item<float>(), 0.0, 1e-7);
}

TEST(PairLoss, IdenticalStaticFramesGiveZeroPhotometricAndGeometryLoss) {
  torch::manual_seed(2);
  const torch::Tensor image = torch::rand({1, 3, 16, 16});
  const torch::Tensor depth = torch::full({1, 1, 16, 16}, 3.0f);
  LossWeights w;
  w.auto_mask = false;  // with identical frames the auto-mask (strictly better than no motion) keeps nothing
  const PairLoss loss = pairwise_loss(image, image, depth, depth, torch::zeros({1, 6}), intrinsics(8, 8, 8), w);
  EXPECT_LT(loss.photometric.item<float>(), 1e-6);
  EXPECT_LT(loss.geometry.item<float>(), 1e-6);
}

TEST(PairLoss, GeometryConsistencyIsZeroForConsistentDepthsUnderMotion) {
  // A fronto-parallel plane at 4 m seen from a camera moved 0.5 m towards it: the reference depth 3.5 m is
  // consistent with the target depth 4 m under T_ref<-tgt = translate(0, 0, -0.5).
  const torch::Tensor tgt_depth = torch::full({1, 1, 16, 16}, 4.0f), ref_depth = torch::full({1, 1, 16, 16}, 3.5f);
  const torch::Tensor pose = torch::tensor({0.0f, 0.0f, -0.5f, 0.0f, 0.0f, 0.0f}).view({1, 6});
  const torch::Tensor image = torch::rand({1, 3, 16, 16});
  LossWeights w;
  w.auto_mask = false;
  const PairLoss loss = pairwise_loss(image, image, tgt_depth, ref_depth, pose, intrinsics(8, 8, 8), w);
  EXPECT_LT(loss.geometry.item<float>(), 1e-6);
  // An inconsistent reference depth is penalised: |4 - 0.5 - 2| / (3.5 + 2) = 0.2727...
  const PairLoss bad = pairwise_loss(image, image, tgt_depth, torch::full({1, 1, 16, 16}, 2.0f), pose,
                                     intrinsics(8, 8, 8), w);
  EXPECT_NEAR(bad.geometry.item<float>(), 1.5 / 5.5, 1e-4);
}

namespace {
// A static snippet (zero poses, constant depth: no geometry inconsistency) with L1 only, so that every
// photometric error is the per-pixel |target - reference| by hand.
SnippetLoss static_snippet_loss(const torch::Tensor& target, const std::vector<torch::Tensor>& references, bool best) {
  const torch::Tensor depth = torch::full({1, 1, 8, 8}, 3.0f), zero = torch::zeros({1, 6});
  std::vector<std::vector<torch::Tensor>> ref_depths(references.size(), {depth});
  LossWeights w;
  w.auto_mask = false;
  w.ssim = false;
  w.best_reference = best;
  return snippet_loss(target, references, {depth}, ref_depths, std::vector<torch::Tensor>(references.size(), zero),
                      std::vector<torch::Tensor>(references.size(), zero), intrinsics(4, 4, 4), w);
}
}  // namespace

TEST(BestReference, APixelHiddenInOneReferenceIsMatchedInTheOther) {
  // Each reference differs from the target in its own patch (something in front of it there), 0.5 brighter.
  const torch::Tensor target = torch::full({1, 3, 8, 8}, 0.2f);
  torch::Tensor left = target.clone(), right = target.clone();
  left.slice(3, 0, 2).add_(0.5);
  right.slice(3, 6, 8).add_(0.5);
  // The mean over the four directions counts each patch (2 of 8 columns, error 0.5) in two of them.
  EXPECT_NEAR(static_snippet_loss(target, {left, right}, false).photometric.item<float>(), 4 * 0.5 * 2 / 8.0, 1e-5);
  // The per-pixel best finds every pixel in the reference where it is not hidden.
  EXPECT_NEAR(static_snippet_loss(target, {left, right}, true).photometric.item<float>(), 0.0, 1e-6);
}

TEST(BestReference, EqualDirectionsWeighAsTheirSum) {
  // One reference 0.1 brighter everywhere: both directions err 0.1 at every pixel. The sum of their means is
  // 0.2; the best of them, counted once per direction, is the same, so the loss weights keep their balance.
  const torch::Tensor target = torch::full({1, 3, 8, 8}, 0.2f);
  EXPECT_NEAR(static_snippet_loss(target, {target + 0.1f}, false).photometric.item<float>(), 0.2, 1e-5);
  EXPECT_NEAR(static_snippet_loss(target, {target + 0.1f}, true).photometric.item<float>(), 0.2, 1e-5);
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

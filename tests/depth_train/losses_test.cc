#include "depth_train/losses.h"

#include <gtest/gtest.h>

#include <cmath>

#include "depth_train/depth_networks.h"
#include "depth_train/snippet_objective.h"

using namespace dcuprl;

namespace {
torch::Tensor intrinsics(double fx, double cx, double cy) {
  return torch::tensor({fx, 0.0, cx, 0.0, fx, cy, 0.0, 0.0, 1.0}, torch::kFloat).view({1, 3, 3});
}
}  // namespace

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

TEST(Networks, ShapesAndDisparityRange) {
  torch::NoGradGuard no_grad;
  DispResNet disp(18, 4);
  PoseResNet pose;
  const torch::Tensor x = normalize_images(torch::randint(0, 256, {2, 3, 64, 96}, torch::kByte));
  disp->train();
  std::vector<torch::Tensor> out = disp->forward(x);
  ASSERT_EQ(out.size(), 4u);
  EXPECT_EQ(out[0].sizes(), (std::vector<int64_t>{2, 1, 64, 96}));
  EXPECT_EQ(out[3].sizes(), (std::vector<int64_t>{2, 1, 8, 12}));
  EXPECT_GE(out[0].min().item<float>(), 0.01f);
  EXPECT_LE(out[0].max().item<float>(), 10.01f);
  disp->eval();
  EXPECT_EQ(disp->forward(x).size(), 1u);
  EXPECT_EQ(pose->forward(x, x).sizes(), (std::vector<int64_t>{2, 6}));
  // torchvision names, so PyTorch ResNet weights load into the encoder.
  const auto params = disp->named_parameters();
  EXPECT_TRUE(params.contains("encoder.encoder.conv1.weight"));
  EXPECT_TRUE(params.contains("encoder.encoder.layer4.1.bn2.bias"));
  EXPECT_TRUE(disp->named_parameters().contains("encoder.encoder.layer2.0.downsample.0.weight"));
  EXPECT_TRUE(pose->named_parameters().contains("encoder.encoder.conv1.weight"));
  EXPECT_EQ(pose->named_parameters()["encoder.encoder.conv1.weight"].size(1), 6);
}

TEST(PoseWarmStart, TheTruePosesDriveTheWarpAndPoseNetRegressesThem) {
  torch::NoGradGuard no_grad;
  torch::manual_seed(3);
  DispResNet disp(18, 1);
  PoseResNet pose;
  disp->eval();
  pose->eval();
  const torch::Tensor tgt = normalize_images(torch::randint(0, 256, {1, 3, 64, 64}, torch::kByte));
  const std::vector<torch::Tensor> refs = {normalize_images(torch::randint(0, 256, {1, 3, 64, 64}, torch::kByte)),
                                           normalize_images(torch::randint(0, 256, {1, 3, 64, 64}, torch::kByte))};
  const torch::Tensor K = intrinsics(32, 32, 32);
  const torch::Tensor truth = torch::tensor({0.02f, 0.0f, -0.03f, 0.0f, 0.05f, 0.0f}).view({1, 1, 6}).expand({2, 1, 6});
  LossWeights w;
  w.pose_supervision = 1.0;
  const SnippetLoss warm = snippet_objective(disp, pose, tgt, refs, K, w, {}, 100.0, truth, -truth);
  // The photometric term is the one of the true poses...
  std::vector<std::vector<torch::Tensor>> ref_depths;
  for (const auto& r : refs) ref_depths.push_back({1.0 / disp->forward(r)[0]});
  const SnippetLoss by_hand = snippet_loss(tgt, refs, {1.0 / disp->forward(tgt)[0]}, ref_depths, {truth[0], truth[1]},
                                           {-truth[0], -truth[1]}, K, LossWeights{});
  EXPECT_NEAR(warm.photometric.item<float>(), by_hand.photometric.item<float>(), 1e-6);
  // ...and the pose term the mean L1 of PoseNet's outputs against them, both directions of both pairs.
  double l1 = 0;
  for (int r = 0; r < 2; ++r) {
    l1 += (pose->forward(tgt, refs[static_cast<size_t>(r)]) - truth[r]).abs().mean().item<double>();
    l1 += (pose->forward(refs[static_cast<size_t>(r)], tgt) + truth[r]).abs().mean().item<double>();
  }
  EXPECT_NEAR(warm.pose.item<float>(), l1 / 4, 1e-6);
  EXPECT_NEAR(warm.total.item<float>(), (warm.photometric + 0.1 * warm.smoothness + 0.5 * warm.geometry + warm.pose).item<float>(), 1e-5);
  // Without the warm start the same call is the paper's objective: no pose term.
  EXPECT_EQ(snippet_objective(disp, pose, tgt, refs, K, LossWeights{}, {}, 100.0, truth, -truth).pose.item<float>(), 0.0f);
}

// depth.warmup_trains_pose_net: false skips PoseNet during the warm start; the depth network's loss and
// gradients are the same bits, PoseNet gets none.
TEST(PoseWarmStart, WithoutPoseNetTheDepthNetworkLearnsTheSame) {
  torch::manual_seed(4);
  DispResNet disp(18, 1);
  PoseResNet pose;
  disp->eval();  // batch statistics of one image would be all the BatchNorm sees; eval keeps it deterministic
  const torch::Tensor tgt = normalize_images(torch::randint(0, 256, {1, 3, 64, 64}, torch::kByte));
  const std::vector<torch::Tensor> refs = {normalize_images(torch::randint(0, 256, {1, 3, 64, 64}, torch::kByte)),
                                           normalize_images(torch::randint(0, 256, {1, 3, 64, 64}, torch::kByte))};
  const torch::Tensor K = intrinsics(32, 32, 32);
  const torch::Tensor truth = torch::tensor({0.02f, 0.0f, -0.03f, 0.0f, 0.05f, 0.0f}).view({1, 1, 6}).expand({2, 1, 6});
  auto gradients = [&](bool trains_pose, SnippetLoss* loss) {
    disp->zero_grad();
    pose->zero_grad();
    LossWeights w;
    w.pose_supervision = 1.0;
    w.warmup_trains_pose = trains_pose;
    *loss = snippet_objective(disp, pose, tgt, refs, K, w, {}, 100.0, truth, -truth);
    loss->total.backward();
    std::vector<torch::Tensor> g;
    for (const auto& p : disp->parameters()) g.push_back(p.grad().clone());
    return g;
  };
  SnippetLoss with_pose, without_pose;
  const auto g_with = gradients(true, &with_pose);
  const auto g_without = gradients(false, &without_pose);
  EXPECT_EQ(with_pose.photometric.item<float>(), without_pose.photometric.item<float>());
  EXPECT_GT(with_pose.pose.item<float>(), 0.0f);
  EXPECT_EQ(without_pose.pose.item<float>(), 0.0f);
  ASSERT_EQ(g_with.size(), g_without.size());
  for (size_t i = 0; i < g_with.size(); ++i) EXPECT_TRUE(torch::equal(g_with[i], g_without[i])) << i;
  for (const auto& p : pose->parameters()) EXPECT_FALSE(p.grad().defined() && p.grad().abs().sum().item<float>() > 0);
}

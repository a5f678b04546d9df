// The snippet objective's warm start: the true poses drive the warp and PoseNet regresses them; without
// PoseNet the depth network learns the same.
#include <gtest/gtest.h>

#include "camera_frames.h"
#include "depth_train/depth_networks.h"
#include "depth_train/snippet_objective.h"

using namespace dcuprl;
using namespace dcuprl::testing;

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

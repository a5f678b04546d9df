// The snippet objective: the pose warm start (the true poses drive the warp and PoseNet regresses them;
// without PoseNet the depth network learns the same) and the networks' passes, separate or joint.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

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

namespace {

// Loss and every parameter's gradient of one objective evaluation (the networks' gradients zeroed first).
struct LossAndGradients {
  double total = 0;
  std::vector<torch::Tensor> gradients;
};

LossAndGradients loss_and_gradients(DispResNet& disp, PoseResNet& pose, const std::function<SnippetLoss()>& objective) {
  disp->zero_grad();
  pose->zero_grad();
  const SnippetLoss loss = objective();
  loss.total.backward();
  LossAndGradients out;
  out.total = loss.total.item<double>();
  for (const auto& p : disp->parameters()) out.gradients.push_back(p.grad().clone());
  for (const auto& p : pose->parameters()) out.gradients.push_back(p.grad().clone());
  return out;
}

struct SnippetBatch {
  torch::Tensor target, K;
  std::vector<torch::Tensor> references;
};

SnippetBatch random_snippets(int64_t batch) {
  SnippetBatch b;
  auto image = [&] { return normalize_images(torch::randint(0, 256, {batch, 3, 64, 64}, torch::kByte)); };
  b.target = image();
  b.references = {image(), image()};
  b.K = intrinsics(32, 32, 32).repeat({batch, 1, 1});
  return b;
}

}  // namespace

// The objective's separate passes are SC-SfMLearner's train step (compute_depth, compute_pose_with_inv, the
// losses) in its order, in training mode: the same loss and gradients, bit for bit.
TEST(SnippetPasses, SeparatePassesAreTheReferenceStepBitForBit) {
  torch::manual_seed(6);
  DispResNet disp(18, 1);
  PoseResNet pose;
  const SnippetBatch b = random_snippets(2);
  const LossAndGradients reference = loss_and_gradients(disp, pose, [&] {
    auto depth = [&](const torch::Tensor& x) { return std::vector<torch::Tensor>{1.0 / disp->forward(x)[0]}; };
    const std::vector<torch::Tensor> tgt_depth = depth(b.target);
    const std::vector<std::vector<torch::Tensor>> ref_depths = {depth(b.references[0]), depth(b.references[1])};
    std::vector<torch::Tensor> poses, poses_inv;
    for (const auto& r : b.references) {
      poses.push_back(pose->forward(b.target, r));
      poses_inv.push_back(pose->forward(r, b.target));
    }
    return snippet_loss(b.target, b.references, tgt_depth, ref_depths, poses, poses_inv, b.K, LossWeights{});
  });
  torch::manual_seed(6);  // the same networks again: BatchNorm's running statistics moved in the first pass
  DispResNet disp2(18, 1);
  PoseResNet pose2;
  const LossAndGradients ours = loss_and_gradients(disp2, pose2, [&] {
    return snippet_objective(disp2, pose2, b.target, b.references, b.K, LossWeights{});
  });
  EXPECT_EQ(ours.total, reference.total);
  ASSERT_EQ(ours.gradients.size(), reference.gradients.size());
  for (size_t i = 0; i < ours.gradients.size(); ++i) {
    EXPECT_TRUE(torch::equal(ours.gradients[i], reference.gradients[i])) << "parameter " << i;
  }
}

// depth.joint_passes runs the same convolutions on the joint batch, and BatchNorm normalises each image set
// with its own statistics (resnet.h). In training mode, on fresh networks of the same seed, loss and
// gradients then agree with the separate passes to float rounding (the batch size changes the kernels'
// summation order): within 1e-4 of the largest gradient entry; and so do BatchNorm's running statistics
// after the step (one update per image set). BatchNorm over the joint batch (the first joint_passes) fails
// both bounds: largest relative gradient difference 1.7, running statistics 0.75 (checked by hand).
TEST(SnippetPasses, JointPassesEqualSeparatePassesUpToRoundingInTrainingMode) {
  const SnippetBatch b = random_snippets(2);
  struct Run {
    LossAndGradients result;
    std::vector<torch::Tensor> buffers;  // running means and variances, batch counts
  };
  auto run = [&](bool joint) {
    torch::manual_seed(7);
    DispResNet disp(18, 1);
    PoseResNet pose;
    Run r;
    r.result = loss_and_gradients(disp, pose, [&] {
      return snippet_objective(disp, pose, b.target, b.references, b.K, LossWeights{}, {}, 100.0, {}, {},
                               NetworkPasses{Precision::fp32, joint});
    });
    for (const auto& buffer : disp->buffers()) r.buffers.push_back(buffer.clone());
    for (const auto& buffer : pose->buffers()) r.buffers.push_back(buffer.clone());
    return r;
  };
  const Run separate = run(false), joint = run(true);
  EXPECT_NEAR(joint.result.total, separate.result.total, 1e-5 * std::abs(separate.result.total));
  auto worst_relative = [](const std::vector<torch::Tensor>& a, const std::vector<torch::Tensor>& b) {
    double worst = 0;
    for (size_t i = 0; i < a.size(); ++i) {
      const double scale = b[i].abs().max().item<double>() + 1e-12;
      worst = std::max(worst, (a[i].to(torch::kDouble) - b[i].to(torch::kDouble)).abs().max().item<double>() / scale);
    }
    return worst;
  };
  ASSERT_EQ(joint.result.gradients.size(), separate.result.gradients.size());
  ASSERT_EQ(joint.buffers.size(), separate.buffers.size());
  const double gradients = worst_relative(joint.result.gradients, separate.result.gradients);
  const double statistics = worst_relative(joint.buffers, separate.buffers);
  EXPECT_LT(gradients, 1e-4) << "largest gradient difference relative to the parameter's largest gradient";
  EXPECT_LT(statistics, 1e-5) << "largest running-statistics difference relative to the buffer's largest entry";
  std::printf("joint vs separate passes (training mode): loss %.9g vs %.9g, largest relative gradient difference %.2g, "
              "running statistics %.2g\n", joint.result.total, separate.result.total, gradients, statistics);
}

// Snippets from a sequences file: resizing, stride, augmentation, and the selection by the stored poses.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "../motion_sequences.h"
#include "collected_stage1.h"
#include "core/sequences_io.h"
#include "depth_train/inverse_warp.h"
#include "depth_train/losses.h"
#include "depth_train/snippet_dataset.h"

namespace fs = std::filesystem;
using namespace dcuprl;
using namespace dcuprl::testing;

TEST(SnippetDataset, FramesAreResizedToTheNetworkInputAndTheTrueWarpStillAligns) {
  // 160 x 128 frames (fx = fy = 80, principal point at the centre) for a 96 x 64 network.
  SnippetDataset data({collected_stage1()}, 4, 96, 64, 0.0, 0);
  Rng rng(1);
  const SnippetRef r = data.train()[3];
  const SnippetBatch b = data.load({r}, false, rng, true, true, 1.0);
  EXPECT_EQ(b.target.sizes(), (std::vector<int64_t>{1, 3, 64, 96}));
  EXPECT_EQ(b.target_depth.sizes(), (std::vector<int64_t>{1, 1, 64, 96}));
  EXPECT_FLOAT_EQ(b.K[0][0][0].item<float>(), 48.0f);
  EXPECT_FLOAT_EQ(b.K[0][1][1].item<float>(), 40.0f);
  EXPECT_FLOAT_EQ(b.K[0][0][2].item<float>(), 48.0f);
  EXPECT_FLOAT_EQ(b.K[0][1][2].item<float>(), 32.0f);
  // The resized frames, depth and intrinsics are one camera: the true depth and pose warp the reference onto
  // the target far better than no warp at all.
  const torch::Tensor pose = b.ref_from_target[1];  // T_ref<-tgt of the t + 4 reference
  const WarpResult w = inverse_warp(b.references[1], b.target_depth, b.target_depth, pose, b.K);
  const torch::Tensor valid = w.valid * (b.target_depth < 99).to(torch::kFloat);
  ASSERT_GT(valid.mean().item<float>(), 0.5f);
  const double warped = mean_on_mask((b.target - w.warped).abs(), valid, 0).item<double>();
  const double unwarped = mean_on_mask((b.target - b.references[1]).abs(), valid, 0).item<double>();
  EXPECT_LT(warped, 0.5 * unwarped) << warped << " vs " << unwarped;
}

TEST(SnippetDataset, SnippetsRespectTheStrideAndAugmentationAdjustsIntrinsics) {
  SnippetDataset data({collected_stage1()}, 4, 160, 128, 0.0, 0);
  // 14 frames and stride 4: centres 4..9 in each of 3 sequences.
  EXPECT_EQ(data.train().size(), 3u * 6u);
  Rng rng(1);
  const SnippetBatch plain = data.load({data.train()[0]}, false, rng);
  EXPECT_EQ(plain.target.sizes(), (std::vector<int64_t>{1, 3, 128, 160}));
  EXPECT_FLOAT_EQ(plain.K[0][0][0].item<float>(), 80.0f);
  EXPECT_FLOAT_EQ(plain.K[0][0][2].item<float>(), 80.0f);
  const SnippetBatch augmented = data.load({data.train()[0]}, true, rng);
  const float fx = augmented.K[0][0][0].item<float>();
  EXPECT_GE(fx, 80.0f);
  EXPECT_LE(fx, 80.0f * 1.16f);
  // With ground truth: the target's depth as stored, unaugmented; no depth unless asked for.
  EXPECT_FALSE(plain.target_depth.defined());
  const SnippetBatch labelled = data.load({data.train()[0]}, false, rng, true);
  std::vector<float> stored(160 * 128);
  const SnippetRef& r = data.train()[0];
  data.stores()[static_cast<size_t>(r.store)]->read_depth(static_cast<size_t>(r.sequence), r.center, stored.data());
  EXPECT_TRUE(torch::equal(labelled.target_depth.reshape({-1}), torch::from_blob(stored.data(), {160 * 128})));
}

TEST(SnippetDataset, SelectionDropsStaticAndFastTurningSnippetsAndKeepsTranslatingOnes) {
  const std::string path = fresh_dir("snippet_selection") + "/known.h5";
  // 12 frames, stride 4: 4 snippets a sequence. At rest; turning 0.1 rad a frame (0.4 between snippet
  // frames) while translating; translating 0.1 m a frame and turning 0.01 rad (0.04).
  write_known_motion(path, {{0.0, 0.0}, {0.1, 0.1}, {0.1, 0.01}}, 12);
  const SnippetDataset data({path}, 4, 32, 32, 0.0, 1, SnippetSelection{0.05, 0.1});
  EXPECT_EQ(data.dropped_static(), 4);
  EXPECT_EQ(data.dropped_rotation(), 4);
  ASSERT_EQ(data.train().size(), 4u);
  for (const SnippetRef& r : data.train()) EXPECT_EQ(r.sequence, 2);
  // With the selection off every snippet is kept.
  EXPECT_EQ(SnippetDataset({path}, 4, 32, 32, 0.0, 1).train().size(), 12u);
}

TEST(SnippetDataset, TruePoseVectorsOfKnownMotionsInPoseNetsParametrisation) {
  auto pose = [](double x, double y, double yaw) { return std::array<double, 7>{x, y, 2, std::cos(yaw / 2), 0, 0, std::sin(yaw / 2)}; };
  auto near = [](const std::array<double, 6>& got, const std::array<double, 6>& want) {
    for (size_t i = 0; i < 6; ++i) EXPECT_NEAR(got[i], want[i], 1e-9) << "component " << i;
  };
  const auto start = pose(1, 1, 0);
  // Forward 0.5 m along body x = camera z: a target point is 0.5 m closer in the reference.
  near(camera_pose_vector(start.data(), pose(1.5, 1, 0).data(), false), {0, 0, -0.5, 0, 0, 0});
  // 0.2 m to the left (body +y = camera -x): points shift right in the reference; the flip mirrors x.
  near(camera_pose_vector(start.data(), pose(1, 1.2, 0).data(), false), {0.2, 0, 0, 0, 0, 0});
  near(camera_pose_vector(start.data(), pose(1, 1.2, 0).data(), true), {-0.2, 0, 0, 0, 0, 0});
  // Turning left by 0.1 rad (about body z = camera -y): R = Ry(0.1), a point ahead moves to the right.
  near(camera_pose_vector(start.data(), pose(1, 1, 0.1).data(), false), {0, 0, 0, 0, 0.1, 0});
  near(camera_pose_vector(start.data(), pose(1, 1, 0.1).data(), true), {0, 0, 0, 0, -0.1, 0});
}

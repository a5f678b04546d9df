// Frame stores, snippet datasets, the model file and DepthModel, including their bad inputs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "../cli_runner.h"
#include "../input_error.h"
#include "../motion_sequences.h"
#include "core/error.h"
#include "core/sequences_io.h"
#include "depth_train/depth_model.h"
#include "depth_train/frame_store.h"
#include "depth_train/inverse_warp.h"
#include "depth_train/losses.h"
#include "depth_train/model_file.h"
#include "depth_train/snippet_dataset.h"

namespace fs = std::filesystem;
using namespace dcuprl;
using namespace dcuprl::testing;

namespace {

// A small stage1 collect shared by the tests of this file.
const std::string& collected() {
  static const std::string path = [] {
    const std::string dir = fresh_dir("depth_data");
    const std::string out = dir + "/seq.h5";
    const CommandResult r = run_tool("collect", "--world stage1 --sequences 3 --length 14 --seed 2 --out " + out +
                                                    " --registry " + dir + "/registry.sqlite");
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return out;
  }();
  return path;
}

}  // namespace

TEST(FrameStore, ReadsTheKittiLayoutThatDatasetExportWrites) {
  const std::string dir = fresh_dir("kitti_layout");
  ASSERT_EQ(run_tool("dataset_export", collected() + " --out " + dir + " --format kitti --val-fraction 0.34").exit_code, 0);
  auto kitti = open_frame_store(dir);
  auto h5 = open_frame_store(collected());
  ASSERT_EQ(kitti->sequences().size(), 3u);
  int val = 0;
  for (size_t i = 0; i < kitti->sequences().size(); ++i) {
    const StoredSequence& s = kitti->sequences()[i];
    EXPECT_EQ(s.frames, 14);
    EXPECT_EQ(s.width, 160);
    // Read back, the intrinsics are the sequences file's, so both give the same warp.
    for (size_t k = 0; k < 9; ++k) EXPECT_NEAR(s.K[k], h5->sequences()[i].K[k], 1e-6) << "K[" << k << "]";
    EXPECT_FALSE(s.has_depth);
    val += s.split == "val";
  }
  // cam.txt holds SC-SfMLearner's convention (pixel j at u = j): the principal point half a pixel lower.
  std::ifstream cam(dir + "/seq_000000/cam.txt");
  std::array<double, 9> K{};
  for (double& k : K) cam >> k;
  EXPECT_NEAR(K[0], 80.0, 1e-6);
  EXPECT_NEAR(K[2], 79.5, 1e-6);
  EXPECT_NEAR(K[5], 63.5, 1e-6);
  EXPECT_GE(val, 1);
  // The JPEG frames are the HDF5 frames up to compression.
  std::vector<uint8_t> a(160 * 128 * 3), b(160 * 128 * 3);
  kitti->read_rgb(1, 5, a.data());
  h5->read_rgb(1, 5, b.data());
  double diff = 0;
  for (size_t i = 0; i < a.size(); ++i) diff += std::abs(int(a[i]) - int(b[i]));
  EXPECT_LT(diff / static_cast<double>(a.size()), 6.0);
  // A training set over both sources.
  SnippetDataset data({collected(), dir}, 4, 160, 128, 0.0, 1);
  EXPECT_GT(data.train().size(), 0u);
}

TEST(FrameStore, MissingIntrinsicsAreAnErrorNamingTheFile) {
  const std::string dir = fresh_dir("kitti_no_cam");
  ASSERT_EQ(run_tool("dataset_export", collected() + " --out " + dir + " --format kitti").exit_code, 0);
  fs::remove(dir + "/seq_000001/cam.txt");
  const std::string msg = input_error_of([&] { open_frame_store(dir); });
  EXPECT_NE(msg.find("seq_000001/cam.txt"), std::string::npos) << msg;
  EXPECT_NE(msg.find("intrinsics"), std::string::npos) << msg;
}

TEST(SnippetDataset, FramesAreResizedToTheNetworkInputAndTheTrueWarpStillAligns) {
  // 160 x 128 frames (fx = fy = 80, principal point at the centre) for a 96 x 64 network.
  SnippetDataset data({collected()}, 4, 96, 64, 0.0, 0);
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
  SnippetDataset data({collected()}, 4, 160, 128, 0.0, 0);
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

TEST(ModelFile, ACheckpointOfAnotherArchitectureIsAnError) {
  const std::string dir = fresh_dir("model_arch");
  DispResNet disp18(18, 1);
  PoseResNet pose;
  DepthModelMeta meta;
  save_depth_model(dir + "/r18.pt", disp18, pose, meta);
  DispResNet disp50(50, 1);
  std::string msg = input_error_of([&] { load_depth_model(dir + "/r18.pt", disp50, nullptr); });
  EXPECT_NE(msg.find("r18.pt"), std::string::npos) << msg;
  EXPECT_NE(msg.find("ResNet18"), std::string::npos) << msg;
  // A file that claims ResNet18 but holds other shapes is caught tensor by tensor.
  meta.layers = 18;
  DispResNet disp18b(18, 1);
  disp18b->encoder->encoder->conv1->weight.set_data(torch::zeros({64, 3, 5, 5}));
  save_depth_model(dir + "/odd.pt", disp18b, pose, meta);
  DispResNet fresh(18, 1);
  msg = input_error_of([&] { load_depth_model(dir + "/odd.pt", fresh, nullptr); });
  EXPECT_NE(msg.find("conv1.weight"), std::string::npos) << msg;
  std::ofstream(dir + "/junk.pt") << "not a model";
  EXPECT_NE(input_error_of([&] { read_depth_model_meta(dir + "/junk.pt"); }).find("junk.pt"), std::string::npos);
}

TEST(DepthModel, MetricDepthIsScaleOverDisparityAndIndependentOfTheBatch) {
  const std::string dir = fresh_dir("depth_model");
  torch::manual_seed(3);
  DispResNet disp(18, 1);
  PoseResNet pose;
  DepthModelMeta meta;
  meta.scale = 2.5;
  meta.scale_kind = "gt_median";
  save_depth_model(dir + "/m.pt", disp, pose, meta);
  auto model = DepthModel::load(dir + "/m.pt", "cpu", 4);
  EXPECT_DOUBLE_EQ(model->scale(), 2.5);
  auto store = open_frame_store(collected());
  std::vector<uint8_t> frames(3 * 160 * 128 * 3);
  for (int k = 0; k < 3; ++k) store->read_rgb(0, k, frames.data() + k * 160 * 128 * 3);
  std::vector<float> batch(3 * 160 * 128), alone(160 * 128);
  model->predict(frames.data(), 3, 160, 128, batch.data());
  model->predict(frames.data() + 2 * 160 * 128 * 3, 1, 160, 128, alone.data());
  EXPECT_TRUE(std::equal(alone.begin(), alone.end(), batch.begin() + 2 * 160 * 128));
  // Against the network itself.
  disp->eval();
  torch::NoGradGuard no_grad;
  torch::Tensor x = torch::from_blob(frames.data(), {1, 128, 160, 3}, torch::kByte).permute({0, 3, 1, 2}).contiguous();
  const float expected = 2.5f / disp->forward(normalize_images(x))[0][0][0][10][20].item<float>();
  EXPECT_NEAR(batch[10 * 160 + 20], expected, 1e-4 * expected);
}

TEST(DepthModel, ASmallerNetworkPredictsAtTheFrameSize) {
  const std::string dir = fresh_dir("depth_model_small");
  torch::manual_seed(4);
  DispResNet disp(18, 1);
  PoseResNet pose;
  DepthModelMeta meta;
  meta.width = 96;
  meta.height = 64;
  save_depth_model(dir + "/m.pt", disp, pose, meta);
  auto model = DepthModel::load(dir + "/m.pt", "cpu", 2);
  EXPECT_EQ(model->width(), 96);
  auto store = open_frame_store(collected());
  std::vector<uint8_t> frame(160 * 128 * 3);
  store->read_rgb(0, 0, frame.data());
  std::vector<float> depth(160 * 128, -1.0f);
  model->predict(frame.data(), 1, 160, 128, depth.data());
  EXPECT_GT(*std::min_element(depth.begin(), depth.end()), 0.0f) << "every pixel of the 160 x 128 frame predicted";
  // The frame shrunk to 96 x 64 (antialiased), the disparity brought back to 160 x 128 (bilinear): at the
  // centre of output pixel (row 64, column 80), which is input position (38.4, 48) minus a half pixel.
  disp->eval();
  torch::NoGradGuard no_grad;
  const torch::Tensor x = torch::from_blob(frame.data(), {1, 128, 160, 3}, torch::kByte).permute({0, 3, 1, 2});
  const torch::Tensor small = torch::nn::functional::interpolate(
      x.to(torch::kFloat) / 255.0,
      torch::nn::functional::InterpolateFuncOptions().size(std::vector<int64_t>{64, 96}).mode(torch::kBilinear).align_corners(false).antialias(true));
  const torch::Tensor d = disp->forward(normalize_images(small.contiguous()))[0][0][0];
  // Output (64, 80) samples the small map at row (64.5 * 0.5 - 0.5) = 31.75, column (80.5 * 0.6 - 0.5) = 47.8.
  const double r0 = 0.25 * d[31][47].item<float>() + 0.75 * d[32][47].item<float>();
  const double r1 = 0.25 * d[31][48].item<float>() + 0.75 * d[32][48].item<float>();
  const double disparity = 0.2 * r0 + 0.8 * r1;
  EXPECT_NEAR(depth[64 * 160 + 80], 1.0 / disparity, 1e-4 / disparity);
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

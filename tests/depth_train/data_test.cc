// Frame stores, snippet datasets, the model file and DepthModel, including their bad inputs.
#include <gtest/gtest.h>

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

TEST(SnippetDataset, FramesOfTheWrongSizeAreAnError) {
  const std::string msg = input_error_of([&] { SnippetDataset(std::vector<std::string>{collected()}, 4, 128, 96, 0.1, 0); });
  EXPECT_NE(msg.find(collected()), std::string::npos) << msg;
  EXPECT_NE(msg.find("160 x 128"), std::string::npos) << msg;
  EXPECT_NE(msg.find("128 x 96"), std::string::npos) << msg;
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
  model->predict(frames.data(), 3, batch.data());
  model->predict(frames.data() + 2 * 160 * 128 * 3, 1, alone.data());
  EXPECT_TRUE(std::equal(alone.begin(), alone.end(), batch.begin() + 2 * 160 * 128));
  // Against the network itself.
  disp->eval();
  torch::NoGradGuard no_grad;
  torch::Tensor x = torch::from_blob(frames.data(), {1, 128, 160, 3}, torch::kByte).permute({0, 3, 1, 2}).contiguous();
  const float expected = 2.5f / disp->forward(normalize_images(x))[0][0][0][10][20].item<float>();
  EXPECT_NEAR(batch[10 * 160 + 20], expected, 1e-4 * expected);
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

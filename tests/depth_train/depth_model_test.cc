// DepthModel: metric depth from the network, independent of the batch, at the frame size.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "../cli_runner.h"
#include "collected_stage1.h"
#include "core/config.h"
#include "core/error.h"
#include "core/sequences_io.h"
#include "depth_train/depth_model.h"
#include "depth_train/frozen_disp_net.h"
#include "depth_train/frame_store.h"
#include "depth_train/model_file.h"

namespace fs = std::filesystem;
using namespace dcuprl;
using namespace dcuprl::testing;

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
  auto store = open_frame_store(collected_stage1());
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
  auto store = open_frame_store(collected_stage1());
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

// depth.inference_graph frozen: the same depths as eager to float rounding, independent of the batch as
// eager's are; fp32 on the CPU only, and a bad config value names its key.
TEST(DepthModel, TheFrozenGraphPredictsWhatTheEagerOneDoes) {
  const std::string dir = fresh_dir("depth_model_frozen");
  torch::manual_seed(6);
  DispResNet disp(18, 1);
  PoseResNet pose;
  DepthModelMeta meta;
  meta.width = 96;
  meta.height = 64;
  meta.scale = 3.0;
  save_depth_model(dir + "/m.pt", disp, pose, meta);
  auto eager = DepthModel::load(dir + "/m.pt", "cpu", 2);
  auto store = open_frame_store(collected_stage1());
  std::vector<uint8_t> frames(2 * 160 * 128 * 3);
  for (int k = 0; k < 2; ++k) store->read_rgb(0, k, frames.data() + k * 160 * 128 * 3);
  std::vector<float> a(2 * 160 * 128), b(2 * 160 * 128), alone(160 * 128);
  eager->predict(frames.data(), 2, 160, 128, a.data());
  // A batch of 2 runs the prepacked graph, one of FrozenDispNet::kLargeBatch the channels-last one.
  for (int max_batch : {2, static_cast<int>(FrozenDispNet::kLargeBatch)}) {
    auto frozen = DepthModel::load(dir + "/m.pt", "cpu", max_batch, Precision::fp32, DepthGraph::frozen);
    EXPECT_EQ(frozen->graph(), DepthGraph::frozen);
    frozen->predict(frames.data(), 2, 160, 128, b.data());
    float worst = 0;
    for (size_t i = 0; i < a.size(); ++i) worst = std::max(worst, std::abs(b[i] - a[i]) / a[i]);
    EXPECT_LT(worst, 1e-4f) << "max batch " << max_batch;
    frozen->predict(frames.data() + 160 * 128 * 3, 1, 160, 128, alone.data());
    EXPECT_TRUE(std::equal(alone.begin(), alone.end(), b.begin() + 160 * 128)) << "max batch " << max_batch;
  }
  EXPECT_THROW(DepthModel::load(dir + "/m.pt", "cpu", 2, Precision::bf16, DepthGraph::frozen), InputError);
  Config config = Config::from_text("depth: {inference_graph: fused}", "bad.yaml");
  try {
    read_depth_graph(config);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("depth.inference_graph"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("fused"), std::string::npos) << e.what();
  }
}

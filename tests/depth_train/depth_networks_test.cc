// The depth networks: output shapes and the disparity range.
#include <gtest/gtest.h>

#include "depth_train/depth_networks.h"

using namespace dcuprl;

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

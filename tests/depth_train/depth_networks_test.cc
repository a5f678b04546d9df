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

// ResNet50's Bottleneck blocks through the same forward, per image set: in training mode two image sets
// in one batch give what two separate passes give (each set normalised with its own statistics).
TEST(Networks, ResNet50ForwardPerImageSetEqualsSeparatePasses) {
  torch::NoGradGuard no_grad;
  torch::manual_seed(3);
  DispResNet disp(50, 4);
  const auto params = disp->named_parameters();
  EXPECT_TRUE(params.contains("encoder.encoder.layer4.2.conv3.weight"));  // torchvision's Bottleneck names
  EXPECT_TRUE(params.contains("encoder.encoder.layer1.0.downsample.0.weight"));
  const torch::Tensor a = normalize_images(torch::randint(0, 256, {2, 3, 64, 96}, torch::kByte));
  const torch::Tensor b = normalize_images(torch::randint(0, 256, {2, 3, 64, 96}, torch::kByte)) * 0.5;
  disp->train();
  const std::vector<torch::Tensor> joint = disp->forward(torch::cat({a, b}), 2);
  const std::vector<torch::Tensor> first = disp->forward(a), second = disp->forward(b);
  ASSERT_EQ(joint.size(), 4u);
  EXPECT_EQ(joint[0].sizes(), (std::vector<int64_t>{4, 1, 64, 96}));
  EXPECT_GE(joint[0].min().item<float>(), 0.01f);
  EXPECT_LE(joint[0].max().item<float>(), 10.01f);
  for (size_t s = 0; s < joint.size(); ++s) {
    const torch::Tensor separate = torch::cat({first[s], second[s]});
    EXPECT_LT((joint[s] - separate).abs().max().item<float>(), 1e-4f * separate.abs().max().item<float>()) << "scale " << s;
  }
  // One batch of both sets normalised together is not the same: the test can tell the two apart.
  const torch::Tensor mixed = disp->forward(torch::cat({a, b}))[0];
  EXPECT_GT((mixed - torch::cat({first[0], second[0]})).abs().max().item<float>(), 1e-3f);
}

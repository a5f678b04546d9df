// The work a roofline divides by the time: MACs of convolutions and matrix products counted against the
// formulas worked by hand for the layers' shapes, forward and backward, in fp32 and under bf16 autocast.
#include <gtest/gtest.h>

#include <torch/torch.h>

#include "depth_train/depth_networks.h"
#include "depth_train/precision.h"
#include "depth_train/work_counter.h"

using namespace dcuprl;

namespace {

torch::nn::Conv2d conv(int64_t cin, int64_t cout, int64_t k, int64_t stride, int64_t pad) {
  return torch::nn::Conv2d(torch::nn::Conv2dOptions(cin, cout, k).stride(stride).padding(pad));
}

}  // namespace

TEST(WorkCounter, ConvolutionsCountOutputsTimesKernelTimesInputChannels) {
  auto stem = conv(3, 64, 7, 2, 3);  // ResNet's first layer: 128 x 160 -> 64 x 80
  auto same = conv(8, 16, 3, 1, 1);
  const torch::Tensor image = torch::rand({2, 3, 128, 160}), features = torch::rand({1, 8, 10, 12});
  WorkCount c;
  {
    torch::NoGradGuard no_grad;
    WorkCounter counter;
    stem->forward(image);
    same->forward(features);
    c = counter.count();
  }
  const double stem_macs = 2.0 * 64 * 64 * 80 * (3 * 7 * 7);  // N x Cout x Hout x Wout x Cin x kh x kw
  const double same_macs = 1.0 * 16 * 10 * 12 * (8 * 3 * 3);
  EXPECT_DOUBLE_EQ(c.convolution_macs, stem_macs + same_macs);
  EXPECT_DOUBLE_EQ(c.matmul_macs, 0.0);
  ASSERT_EQ(c.layers.size(), 2u);
  EXPECT_EQ(c.layers[0].layer, "conv 7x7/2 3->64 at 64x80 x2");
  EXPECT_EQ(c.layers[0].calls, 1);
  EXPECT_EQ(c.layers[1].layer, "conv 3x3/1 8->16 at 10x12 x1");
}

// at::conv2d with its defaults passes one-element stride, padding and dilation lists ([1], [0], [1]) that
// stand for both dimensions; a counter that read a second element would count garbage.
TEST(WorkCounter, OneValueListsStandForBothDimensions) {
  const torch::Tensor x = torch::rand({1, 8, 10, 12}), w = torch::rand({16, 8, 3, 3});
  WorkCount c;
  {
    torch::NoGradGuard no_grad;
    WorkCounter counter;
    at::conv2d(x, w);                                 // 8 x 10 out
    at::conv2d(x, w, {}, /*stride=*/2, /*padding=*/1);  // 5 x 6 out
    c = counter.count();
  }
  EXPECT_DOUBLE_EQ(c.convolution_macs, (16.0 * 8 * 10 + 16.0 * 5 * 6) * (8 * 3 * 3));
  ASSERT_EQ(c.layers.size(), 2u);
  EXPECT_EQ(c.layers[0].layer, "conv 3x3/1 8->16 at 8x10 x1");
  EXPECT_EQ(c.layers[1].layer, "conv 3x3/2 8->16 at 5x6 x1");
}

TEST(WorkCounter, BackwardCountsTheInputAndWeightGradientsItComputes) {
  auto first = conv(3, 4, 3, 1, 1), second = conv(4, 5, 3, 1, 1);
  const torch::Tensor x = torch::rand({2, 3, 6, 7});  // no gradient wanted: the first layer's input grad is skipped
  const double first_macs = 2.0 * 4 * 6 * 7 * (3 * 9), second_macs = 2.0 * 5 * 6 * 7 * (4 * 9);
  WorkCounter counter;
  const torch::Tensor y = second->forward(first->forward(x)).sum();
  EXPECT_DOUBLE_EQ(counter.count().convolution_macs, first_macs + second_macs);
  y.backward();
  // The second layer: input and weight gradients; the first: its weight's only.
  EXPECT_DOUBLE_EQ(counter.count().convolution_macs, first_macs + second_macs + 2 * second_macs + first_macs);
}

TEST(WorkCounter, LinearLayersCountAsMatrixProductsForwardAndBackward) {
  torch::nn::Linear fc(1024, 256);
  const torch::Tensor x = torch::rand({128, 1024}, torch::requires_grad());
  const double forward = 128.0 * 1024 * 256;
  WorkCounter counter;
  const torch::Tensor y = fc->forward(x).sum();
  EXPECT_DOUBLE_EQ(counter.count().matmul_macs, forward);
  y.backward();  // the input gradient and the weight gradient: one forward's MACs each
  EXPECT_DOUBLE_EQ(counter.count().matmul_macs, 3 * forward);
  EXPECT_DOUBLE_EQ(counter.count().convolution_macs, 0.0);
}

TEST(WorkCounter, Bf16AutocastCountsTheSameWorkOnce) {
  DispResNet disp(18, 1);
  disp->eval();
  torch::NoGradGuard no_grad;
  const torch::Tensor x = torch::rand({1, 3, 64, 96});
  double fp32 = 0, bf16 = 0;
  {
    WorkCounter counter;
    disp->forward(x);
    fp32 = counter.count().macs();
  }
  {
    WorkCounter counter;
    const AutocastGuard autocast(Precision::bf16, false);
    disp->forward(x);
    bf16 = counter.count().macs();
  }
  EXPECT_GT(fp32, 1e8);  // DispResNet18: 1.34 GMAC at 160 x 128, so about 0.4 at 96 x 64
  EXPECT_LT(fp32, 1e9);
  EXPECT_DOUBLE_EQ(bf16, fp32);
}

TEST(WorkCounter, CountsOnlyWhileItLivesAndOneAtATime) {
  auto layer = conv(3, 4, 3, 1, 1);
  const torch::Tensor x = torch::rand({1, 3, 8, 8});
  torch::NoGradGuard no_grad;
  layer->forward(x);  // before: not counted
  WorkCounter counter;
  EXPECT_THROW(WorkCounter second, std::logic_error);
  layer->forward(x);
  EXPECT_EQ(counter.count().layers.size(), 1u);
  EXPECT_EQ(counter.count().layers[0].calls, 1);
}

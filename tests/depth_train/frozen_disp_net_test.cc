// The frozen inference graphs (prepacked and channels-last) and the padded decoder against DispResNet's eager eval-mode forward.
#include <gtest/gtest.h>

#include "depth_train/frozen_disp_net.h"

using namespace dcuprl;

namespace {

// BatchNorm statistics away from the initial (mean 0, var 1, weight 1, bias 0), so that folding them into
// the convolutions changes the weights: a fold that dropped a term would show.
void randomize_batch_norms(DispResNet& disp) {
  torch::NoGradGuard no_grad;
  for (auto& m : disp->modules(false)) {
    if (auto* b = m->as<torch::nn::BatchNorm2d>()) {
      b->running_mean.uniform_(-0.5, 0.5);
      b->running_var.uniform_(0.5, 2.0);
      b->weight.uniform_(0.5, 1.5);
      b->bias.uniform_(-0.2, 0.2);
    }
  }
}

void expect_same_as_eager(int layers, int64_t batch) {
  torch::manual_seed(5);
  DispResNet disp(layers, 4);
  randomize_batch_norms(disp);
  disp->eval();
  torch::NoGradGuard no_grad;
  const torch::Tensor x = normalize_images(torch::randint(0, 256, {batch, 3, 64, 96}, torch::kByte));
  const torch::Tensor eager = disp->forward(x)[0];
  EXPECT_GT((eager - eager.mean()).abs().max().item<float>(), 1e-3f);  // not a constant map
  FrozenDispNet prepacked(disp, FrozenForm::prepacked), channels_last(disp, FrozenForm::channels_last);
  for (FrozenDispNet* frozen : {&prepacked, &channels_last}) {
    const torch::Tensor fast = frozen->forward(x);
    ASSERT_EQ(fast.sizes(), eager.sizes());
    EXPECT_TRUE(fast.is_contiguous());
    // Float rounding of the folded weights only: disparities in [0.01, 10.01] agree to 1e-4 relative.
    EXPECT_LT(((fast - eager).abs() / eager).max().item<float>(), 1e-4f)
        << "ResNet" << layers << ", batch " << batch << (frozen == &prepacked ? ", prepacked" : ", channels-last");
  }
  // The weights were copied: changing the network afterwards leaves the frozen graphs as they were.
  const torch::Tensor before = prepacked.forward(x), before_cl = channels_last.forward(x);
  disp->decoder[10]->as<torch::nn::Module>()->parameters()[0].add_(1.0);
  disp->encoder->parameters()[0].add_(1.0);
  EXPECT_TRUE(torch::equal(prepacked.forward(x), before));
  EXPECT_TRUE(torch::equal(channels_last.forward(x), before_cl));
}

}  // namespace

TEST(FrozenDispNet, ResNet18MatchesEagerForward) {
  expect_same_as_eager(18, 1);
  expect_same_as_eager(18, 3);
}

TEST(FrozenDispNet, ResNet50MatchesEagerForward) { expect_same_as_eager(50, 2); }

// The padded decoder in the plain layout runs the same convolutions on the same numbers as the plain decoder
// (pad, upsample, cat), so it gives the plain decoder's disparity bit for bit, and DispResNet's inference
// (eval mode, no gradients: the padded decoder) is its eval-mode forward with gradients (the plain one).
TEST(PaddedDecoder, GivesThePlainDecodersDisparityBitForBit) {
  torch::manual_seed(6);
  DispResNet disp(18, 4);
  disp->eval();
  const torch::Tensor x = normalize_images(torch::randint(0, 256, {2, 3, 64, 96}, torch::kByte));
  const torch::Tensor plain = disp->forward(x)[0].detach();  // gradients on: the plain decoder
  torch::NoGradGuard no_grad;
  const torch::Tensor inference = disp->forward(x)[0];  // inference: the padded decoder
  const torch::Tensor padded =
      padded_decoder_disparity(disp->encoder->forward(x), decoder_convolutions(disp->decoder), at::MemoryFormat::Contiguous);
  ASSERT_EQ(padded.sizes(), plain.sizes());
  EXPECT_TRUE(torch::equal(padded, plain)) << "max |difference| " << (padded - plain).abs().max().item<float>();
  EXPECT_TRUE(torch::equal(inference, plain));
  EXPECT_GT((plain - plain.mean()).abs().max().item<float>(), 1e-3f);  // not a constant map
}

TEST(FrozenDispNet, RefusesWhatItWasNotBuiltFor) {
  DispResNet disp(18, 4);
  disp->eval();
  torch::NoGradGuard no_grad;
  for (FrozenForm form : {FrozenForm::prepacked, FrozenForm::channels_last}) {
    FrozenDispNet frozen(disp, form);
    EXPECT_THROW(frozen.forward(torch::zeros({1, 3, 64, 96}, torch::kDouble)), std::invalid_argument);
  }
}

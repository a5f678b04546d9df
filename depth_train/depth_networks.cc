#include "depth_train/depth_networks.h"

#include <ATen/autocast_mode.h>

#include "depth_train/padded_decoder.h"

namespace dcuprl {
namespace {

namespace nn = torch::nn;
namespace F = torch::nn::functional;

const std::vector<int64_t> kDecoderChannels = {16, 32, 64, 128, 256};

// Conv3x3 with reflection padding, then ELU (monodepth2's ConvBlock), or without ELU for the outputs.
struct Conv3x3Impl : nn::Module {
  Conv3x3Impl(int64_t in, int64_t out, bool elu) : elu(elu) {
    conv = register_module("conv", nn::Conv2d(nn::Conv2dOptions(in, out, 3)));
  }
  torch::Tensor forward(const torch::Tensor& x) {
    torch::Tensor y = conv(F::pad(x, F::PadFuncOptions({1, 1, 1, 1}).mode(torch::kReflect)));
    return elu ? torch::elu(y) : y;
  }
  nn::Conv2d conv{nullptr};
  bool elu;
};
TORCH_MODULE(Conv3x3);

}  // namespace

torch::Tensor normalize_images(const torch::Tensor& images) {
  torch::Tensor x = images.scalar_type() == torch::kByte ? images.to(torch::kFloat) / 255.0 : images;
  return (x - 0.45) / 0.225;
}

DispResNetImpl::DispResNetImpl(int layers, int scales_) : scales(scales_) {
  encoder = register_module("encoder", EncoderWrapper(layers, 1));
  const std::vector<int64_t> enc = encoder->encoder->channels();
  decoder = register_module("decoder", nn::ModuleList());
  for (int i = 4; i >= 0; --i) {
    const int64_t in0 = i == 4 ? enc[4] : kDecoderChannels[static_cast<size_t>(i + 1)];
    decoder->push_back(Conv3x3(in0, kDecoderChannels[static_cast<size_t>(i)], true));
    const int64_t in1 = kDecoderChannels[static_cast<size_t>(i)] + (i > 0 ? enc[static_cast<size_t>(i - 1)] : 0);
    decoder->push_back(Conv3x3(in1, kDecoderChannels[static_cast<size_t>(i)], true));
  }
  for (int s = 0; s < scales; ++s) decoder->push_back(Conv3x3(kDecoderChannels[static_cast<size_t>(s)], 1, false));
}

std::vector<torch::Tensor> DispResNetImpl::forward(const torch::Tensor& normalized_rgb, int64_t image_sets) {
  const std::vector<torch::Tensor> features = encoder->forward(normalized_rgb, image_sets);
  if (!is_training() && !torch::GradMode::is_enabled() && normalized_rgb.device().is_cpu() &&
      normalized_rgb.scalar_type() == torch::kFloat && !at::autocast::is_cpu_enabled()) {
    // fp32 CPU inference: the same disparity bit for bit, without the separate pad, upsample and cat copies.
    return {padded_decoder_disparity(features, decoder_convolutions(decoder), at::MemoryFormat::Contiguous)};
  }
  std::vector<torch::Tensor> disparities(static_cast<size_t>(scales));
  torch::Tensor x = features[4];
  size_t k = 0;
  for (int i = 4; i >= 0; --i) {
    x = decoder[k++]->as<Conv3x3>()->forward(x);
    x = F::interpolate(x, F::InterpolateFuncOptions().scale_factor(std::vector<double>{2.0, 2.0}).mode(torch::kNearest));
    if (i > 0) x = torch::cat({x, features[static_cast<size_t>(i - 1)]}, 1);
    x = decoder[k++]->as<Conv3x3>()->forward(x);
    if (i < scales && (is_training() || i == 0)) {
      const size_t conv_index = 10 + static_cast<size_t>(i);
      disparities[static_cast<size_t>(i)] =
          kDisparityScale * torch::sigmoid(decoder[conv_index]->as<Conv3x3>()->forward(x)) + kDisparityMin;
    }
  }
  if (!is_training()) disparities.resize(1);
  return disparities;
}

PoseResNetImpl::PoseResNetImpl() {
  encoder = register_module("encoder", EncoderWrapper(18, 2));
  decoder = register_module("decoder", nn::ModuleList());
  decoder->push_back(nn::Conv2d(nn::Conv2dOptions(512, 256, 1)));                 // squeeze
  decoder->push_back(nn::Conv2d(nn::Conv2dOptions(256, 256, 3).padding(1)));      // pose_0
  decoder->push_back(nn::Conv2d(nn::Conv2dOptions(256, 256, 3).padding(1)));      // pose_1
  decoder->push_back(nn::Conv2d(nn::Conv2dOptions(256, 6, 1)));                   // pose_2
}

torch::Tensor PoseResNetImpl::forward(const torch::Tensor& target, const torch::Tensor& reference, int64_t image_sets) {
  torch::Tensor x = encoder->forward(torch::cat({target, reference}, 1), image_sets)[4];
  x = torch::relu(decoder[0]->as<nn::Conv2d>()->forward(x));
  x = torch::relu(decoder[1]->as<nn::Conv2d>()->forward(x));
  x = torch::relu(decoder[2]->as<nn::Conv2d>()->forward(x));
  x = decoder[3]->as<nn::Conv2d>()->forward(x);
  return 0.01 * x.mean({2, 3});
}

}  // namespace dcuprl

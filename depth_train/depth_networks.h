// SC-SfMLearner's networks (REFERENCE.md). DispResNet: ResNet encoder + a decoder of 3x3 reflection-padded
// convolutions with ELU, nearest x2 upsampling and skip connections, disparity 10 sigmoid(x) + 0.01 at four
// scales (full resolution first); depth = 1 / disparity. PoseResNet: a 6-channel ResNet18 on (target,
// reference) and a small decoder to (tx, ty, tz, rx, ry, rz) x 0.01, the transform T_ref<-tgt.
// Encoder parameters carry torchvision names under "encoder.encoder." (as in the reference code), so
// ImageNet or PyTorch-trained encoder weights load; decoder names are "decoder.N.*", our own.
#pragma once
#include <torch/torch.h>

#include <vector>

#include "depth_train/resnet.h"

namespace dcuprl {

// disparity = kDisparityScale sigmoid(x) + kDisparityMin (SC-SfMLearner's DispResNet).
inline constexpr double kDisparityScale = 10.0, kDisparityMin = 0.01;

// Input of every network: images normalised as (x / 255 - 0.45) / 0.225.
torch::Tensor normalize_images(const torch::Tensor& uint8_or_unit_images);

struct EncoderWrapperImpl : torch::nn::Module {  // gives the reference's "encoder.encoder." prefix
  EncoderWrapperImpl(int layers, int input_images) { encoder = register_module("encoder", ResNetEncoder(layers, input_images)); }
  std::vector<torch::Tensor> forward(const torch::Tensor& x, int64_t image_sets = 1) { return encoder->forward(x, image_sets); }
  ResNetEncoder encoder{nullptr};
};
TORCH_MODULE(EncoderWrapper);

struct DispResNetImpl : torch::nn::Module {
  explicit DispResNetImpl(int layers = 18, int scales = 4);
  // Disparities at `scales` resolutions, full resolution first; in training mode all of them, in eval
  // mode only the first.
  std::vector<torch::Tensor> forward(const torch::Tensor& normalized_rgb, int64_t image_sets = 1);  // resnet.h

  EncoderWrapper encoder{nullptr};
  torch::nn::ModuleList decoder{nullptr};  // upconv (4,0) (4,1) ... (0,0) (0,1), then dispconv 0..3
  int scales;
};
TORCH_MODULE(DispResNet);

struct PoseResNetImpl : torch::nn::Module {
  PoseResNetImpl();
  // [B,6] (tx, ty, tz, rx, ry, rz): the pose of the target camera in the reference camera's frame.
  torch::Tensor forward(const torch::Tensor& normalized_target, const torch::Tensor& normalized_reference,
                        int64_t image_sets = 1);  // resnet.h

  EncoderWrapper encoder{nullptr};
  torch::nn::ModuleList decoder{nullptr};  // squeeze, pose_0, pose_1, pose_2 (registered as decoder.net.N)
};
TORCH_MODULE(PoseResNet);

}  // namespace dcuprl

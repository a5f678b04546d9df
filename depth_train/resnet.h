// ResNet encoders written by hand (LibTorch C++ has no torchvision) with torchvision's parameter names, so
// a state_dict saved from PyTorch loads: conv1, bn1, layer1.0.conv1, layer1.0.downsample.0, ...
// forward() returns SC-SfMLearner's five feature maps: relu(bn1(conv1)) and layer1..4.
//
// image_sets > 1: the batch is that many image sets back to back (equal parts), and in training mode every
// BatchNorm normalises each part with the part's own statistics and updates its running statistics once per
// part, in order: what separate passes over the parts compute, with the convolutions run once on the whole
// batch (depth.joint_passes). In eval mode the running statistics are used and the parts need no care.
#pragma once
#include <torch/torch.h>

#include <vector>

namespace dcuprl {

struct ResNetEncoderImpl : torch::nn::Module {
  // layers: 18 or 50. input_images: 1 (RGB) or 2 (PoseNet's target + reference, 6 channels).
  ResNetEncoderImpl(int layers, int input_images);
  std::vector<torch::Tensor> forward(torch::Tensor x, int64_t image_sets = 1);
  std::vector<int64_t> channels() const { return channels_; }  // of the five feature maps

  torch::nn::Conv2d conv1{nullptr};
  torch::nn::BatchNorm2d bn1{nullptr};
  torch::nn::Sequential layer1{nullptr}, layer2{nullptr}, layer3{nullptr}, layer4{nullptr};

 private:
  std::vector<int64_t> channels_;
};
TORCH_MODULE(ResNetEncoder);

}  // namespace dcuprl

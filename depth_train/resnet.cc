#include "depth_train/resnet.h"

#include <stdexcept>
#include <string>

namespace dcuprl {
namespace {

namespace nn = torch::nn;

nn::Conv2d conv(int64_t in, int64_t out, int64_t k, int64_t stride, int64_t pad) {
  return nn::Conv2d(nn::Conv2dOptions(in, out, k).stride(stride).padding(pad).bias(false));
}

// BatchNorm over `image_sets` equal parts of the batch, each with its own training statistics (resnet.h).
torch::Tensor batch_norm(nn::BatchNorm2dImpl& bn, const torch::Tensor& x, int64_t image_sets) {
  if (image_sets <= 1 || !bn.is_training()) return bn.forward(x);
  if (x.size(0) % image_sets != 0) {
    throw std::invalid_argument("ResNet encoder: a batch of " + std::to_string(x.size(0)) + " is not " +
                                std::to_string(image_sets) + " equal image sets");
  }
  std::vector<torch::Tensor> parts;
  for (const torch::Tensor& part : x.chunk(image_sets)) parts.push_back(bn.forward(part));
  return torch::cat(parts);
}

// The downsample branch (conv, BatchNorm) as a Sequential keeps torchvision's names downsample.0 / .1.
torch::Tensor downsample_forward(nn::Sequential& downsample, const torch::Tensor& x, int64_t image_sets) {
  return batch_norm(*downsample[1]->as<nn::BatchNorm2d>(), downsample[0]->as<nn::Conv2d>()->forward(x), image_sets);
}

struct BasicBlockImpl : nn::Module {
  static constexpr int64_t kExpansion = 1;
  BasicBlockImpl(int64_t in, int64_t planes, int64_t stride) {
    conv1 = register_module("conv1", conv(in, planes, 3, stride, 1));
    bn1 = register_module("bn1", nn::BatchNorm2d(planes));
    conv2 = register_module("conv2", conv(planes, planes, 3, 1, 1));
    bn2 = register_module("bn2", nn::BatchNorm2d(planes));
    if (stride != 1 || in != planes) {
      downsample = register_module("downsample", nn::Sequential(conv(in, planes, 1, stride, 0), nn::BatchNorm2d(planes)));
    }
  }
  torch::Tensor forward(torch::Tensor x, int64_t sets) {
    torch::Tensor out = torch::relu(batch_norm(*bn1, conv1(x), sets));
    out = batch_norm(*bn2, conv2(out), sets);
    return torch::relu(out + (downsample ? downsample_forward(downsample, x, sets) : x));
  }
  nn::Conv2d conv1{nullptr}, conv2{nullptr};
  nn::BatchNorm2d bn1{nullptr}, bn2{nullptr};
  nn::Sequential downsample{nullptr};
};
TORCH_MODULE(BasicBlock);

struct BottleneckImpl : nn::Module {
  static constexpr int64_t kExpansion = 4;
  BottleneckImpl(int64_t in, int64_t planes, int64_t stride) {
    conv1 = register_module("conv1", conv(in, planes, 1, 1, 0));
    bn1 = register_module("bn1", nn::BatchNorm2d(planes));
    conv2 = register_module("conv2", conv(planes, planes, 3, stride, 1));
    bn2 = register_module("bn2", nn::BatchNorm2d(planes));
    conv3 = register_module("conv3", conv(planes, planes * kExpansion, 1, 1, 0));
    bn3 = register_module("bn3", nn::BatchNorm2d(planes * kExpansion));
    if (stride != 1 || in != planes * kExpansion) {
      downsample = register_module(
          "downsample", nn::Sequential(conv(in, planes * kExpansion, 1, stride, 0), nn::BatchNorm2d(planes * kExpansion)));
    }
  }
  torch::Tensor forward(torch::Tensor x, int64_t sets) {
    torch::Tensor out = torch::relu(batch_norm(*bn1, conv1(x), sets));
    out = torch::relu(batch_norm(*bn2, conv2(out), sets));
    out = batch_norm(*bn3, conv3(out), sets);
    return torch::relu(out + (downsample ? downsample_forward(downsample, x, sets) : x));
  }
  nn::Conv2d conv1{nullptr}, conv2{nullptr}, conv3{nullptr};
  nn::BatchNorm2d bn1{nullptr}, bn2{nullptr}, bn3{nullptr};
  nn::Sequential downsample{nullptr};
};
TORCH_MODULE(Bottleneck);

template <class Block>
nn::Sequential make_layer(int64_t& in, int64_t planes, int blocks, int64_t stride) {
  nn::Sequential layer;
  layer->push_back(Block(in, planes, stride));
  in = planes * Block::Impl::kExpansion;
  for (int i = 1; i < blocks; ++i) layer->push_back(Block(in, planes, 1));
  return layer;
}

torch::Tensor layer_forward(nn::Sequential& layer, torch::Tensor x, int64_t image_sets) {
  for (size_t i = 0; i < layer->size(); ++i) {
    if (auto* basic = layer[i]->as<BasicBlockImpl>()) {
      x = basic->forward(x, image_sets);
    } else {
      x = layer[i]->as<BottleneckImpl>()->forward(x, image_sets);
    }
  }
  return x;
}

}  // namespace

ResNetEncoderImpl::ResNetEncoderImpl(int layers, int input_images) {
  if (layers != 18 && layers != 50) throw std::invalid_argument("ResNet encoder: layers must be 18 or 50");
  conv1 = register_module("conv1", conv(3 * input_images, 64, 7, 2, 3));
  bn1 = register_module("bn1", nn::BatchNorm2d(64));
  int64_t in = 64;
  if (layers == 18) {
    layer1 = register_module("layer1", make_layer<BasicBlock>(in, 64, 2, 1));
    layer2 = register_module("layer2", make_layer<BasicBlock>(in, 128, 2, 2));
    layer3 = register_module("layer3", make_layer<BasicBlock>(in, 256, 2, 2));
    layer4 = register_module("layer4", make_layer<BasicBlock>(in, 512, 2, 2));
    channels_ = {64, 64, 128, 256, 512};
  } else {
    layer1 = register_module("layer1", make_layer<Bottleneck>(in, 64, 3, 1));
    layer2 = register_module("layer2", make_layer<Bottleneck>(in, 128, 4, 2));
    layer3 = register_module("layer3", make_layer<Bottleneck>(in, 256, 6, 2));
    layer4 = register_module("layer4", make_layer<Bottleneck>(in, 512, 3, 2));
    channels_ = {64, 256, 512, 1024, 2048};
  }
  // torchvision's initialisation: Kaiming normal (fan_out) for convolutions, BatchNorm weight 1, bias 0.
  for (auto& m : modules(false)) {
    if (auto* c = m->as<nn::Conv2d>()) {
      nn::init::kaiming_normal_(c->weight, 0.0, torch::kFanOut, torch::kReLU);
    } else if (auto* b = m->as<nn::BatchNorm2d>()) {
      nn::init::ones_(b->weight);
      nn::init::zeros_(b->bias);
    }
  }
}

std::vector<torch::Tensor> ResNetEncoderImpl::forward(torch::Tensor x, int64_t image_sets) {
  std::vector<torch::Tensor> features;
  features.push_back(torch::relu(batch_norm(*bn1, conv1(x), image_sets)));
  features.push_back(layer_forward(layer1, torch::max_pool2d(features.back(), 3, 2, 1), image_sets));
  features.push_back(layer_forward(layer2, features.back(), image_sets));
  features.push_back(layer_forward(layer3, features.back(), image_sets));
  features.push_back(layer_forward(layer4, features.back(), image_sets));
  return features;
}

}  // namespace dcuprl

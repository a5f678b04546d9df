// FrozenDispNet: DispResNet's inference pass (eval mode, full-resolution disparity only) as a frozen
// TorchScript graph that LibTorch's optimize_for_inference rewrites for oneDNN: BatchNorm folded into the
// convolutions, weights prepacked once instead of reordered on every call, activations fused where oneDNN
// fuses them (what torch.jit.freeze + torch.jit.optimize_for_inference do for a PyTorch user). The network's
// weights are copied in at construction; later changes to the DispResNet are not seen. fp32 on the CPU only.
// Its disparities differ from DispResNet::forward's by float rounding (the folded weights), not by the math.
#pragma once
#include <torch/csrc/jit/api/module.h>
#include <torch/torch.h>

#include "depth_train/depth_networks.h"

namespace dcuprl {

class FrozenDispNet {
 public:
  explicit FrozenDispNet(DispResNet& disp);
  // normalized_rgb [B,3,H,W] fp32 (normalize_images) -> disparity [B,1,H,W], as DispResNet::forward()[0].
  torch::Tensor forward(const torch::Tensor& normalized_rgb);

 private:
  torch::jit::Module module_;
};

}  // namespace dcuprl

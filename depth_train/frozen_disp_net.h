// FrozenDispNet: DispResNet's inference pass (eval mode, full-resolution disparity only) as frozen
// TorchScript, BatchNorm folded into the convolutions (torch.jit.freeze), in one of two forms, the faster one
// for the batch size the caller runs (DepthModel's batch is fixed). Small batches run the whole network rewritten by LibTorch's optimize_for_inference for oneDNN:
// weights prepacked once instead of reordered on every call, activations fused (what torch.jit.freeze +
// torch.jit.optimize_for_inference do for a PyTorch user). That rewrite converts every activation to and
// from oneDNN's layout around the decoder's pads, upsampling and concatenations, which costs more than the
// prepacking saves once the batch is large; large batches run the frozen encoder on channels-last tensors and
// the padded decoder (padded_decoder.h), where oneDNN reads and writes channels-last without reorders. The
// network's weights are copied in at construction; later changes to the DispResNet are not seen. fp32 on the
// CPU only. Its disparities differ from DispResNet::forward's by float rounding (the folded weights and the
// convolutions' layout), not by the math.
#pragma once
#include <torch/csrc/jit/api/module.h>
#include <torch/torch.h>

#include "depth_train/depth_networks.h"
#include "depth_train/padded_decoder.h"

namespace dcuprl {

enum class FrozenForm { prepacked, channels_last };

class FrozenDispNet {
 public:
  // From kLargeBatch frames on, channels-last. bench_depth's BM_FrozenGraphs at 96 x 64, 2 threads: the
  // prepacked graph 10 % faster at batch 8, the channels-last one 14 % at batch 16.
  static constexpr int64_t kLargeBatch = 12;
  static FrozenForm form_for_batch(int64_t batch) {
    return batch < kLargeBatch ? FrozenForm::prepacked : FrozenForm::channels_last;
  }
  FrozenDispNet(DispResNet& disp, FrozenForm form);
  // normalized_rgb [B,3,H,W] fp32 (normalize_images) -> disparity [B,1,H,W], as DispResNet::forward()[0].
  torch::Tensor forward(const torch::Tensor& normalized_rgb);

 private:
  FrozenForm form_;
  torch::jit::Module graph_;     // prepacked: the whole network; channels-last: the encoder's five feature maps
  DecoderConvolutions decoder_;  // channels-last only: copies of the decoder's convolutions
};

}  // namespace dcuprl

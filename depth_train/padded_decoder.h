// DispResNet's decoder (depth_networks.h) for inference, each reflection pad written into the buffer the
// next convolution reads: the nearest x2 upsampling, the skip concatenation and the pad are one pass into a
// [B, C, H+2, W+2] buffer whose border is then mirrored, and the ELU's output goes into the inside of the next
// padded buffer. The plain decoder writes each joined activation three times (upsampled, concatenated,
// padded); this writes it once. The copies are exact: in the plain layout the disparity is the plain
// decoder's bit for bit (DispResNetImpl::forward uses it for fp32 CPU inference). Channels-last buffers
// let oneDNN's convolutions skip their reorders (FrozenDispNet's large batches); the rounding then differs.
#pragma once
#include <torch/torch.h>

#include <vector>

#include "depth_train/depth_networks.h"

namespace dcuprl {

struct DecoderConvolutions {
  // The 3x3 convolutions upconv (4,0) (4,1) ... (0,0) (0,1), then dispconv 0 (its 11 first decoder entries).
  std::vector<at::Tensor> weight, bias;
};

// DispResNetImpl::decoder's convolutions (the tensors themselves, not copies).
DecoderConvolutions decoder_convolutions(torch::nn::ModuleList& decoder);

// features: the encoder's five feature maps, finest first. format: the layout of every buffer and so of
// every decoder convolution (channels-last lets oneDNN skip its reorders). -> disparity [B,1,H,W] at the
// finest feature's x2 resolution, 10 sigmoid(x) + 0.01, contiguous.
at::Tensor padded_decoder_disparity(const std::vector<at::Tensor>& features, const DecoderConvolutions& convs,
                                    at::MemoryFormat format);

}  // namespace dcuprl

#include "depth_train/padded_decoder.h"

namespace dcuprl {
namespace {

at::Tensor padded_buffer(const at::Tensor& like, int64_t channels, int64_t height, int64_t width, at::MemoryFormat format) {
  return at::empty({like.size(0), channels, height + 2, width + 2}, like.options().memory_format(format));
}

at::Tensor inside(const at::Tensor& padded, int64_t first_channel, int64_t channels) {
  return padded.narrow(1, first_channel, channels).slice(2, 1, padded.size(2) - 1).slice(3, 1, padded.size(3) - 1);
}

// Reflection pad 1 of a buffer whose inside is written: rows 0 and H+1 from rows 2 and H-1, then columns
// 0 and W+1 (corners included) from columns 2 and W-1, as torch's reflection_pad2d.
void mirror_border(at::Tensor& padded) {
  const int64_t h = padded.size(2), w = padded.size(3);
  at::Tensor rows = padded.slice(3, 1, w - 1);
  rows.select(2, 0).copy_(rows.select(2, 2));
  rows.select(2, h - 1).copy_(rows.select(2, h - 3));
  padded.select(3, 0).copy_(padded.select(3, 2));
  padded.select(3, w - 1).copy_(padded.select(3, w - 3));
}

}  // namespace

DecoderConvolutions decoder_convolutions(torch::nn::ModuleList& decoder) {
  DecoderConvolutions convs;
  for (size_t k = 0; k <= 10; ++k) {
    auto& c = *decoder[k]->named_children()["conv"]->as<torch::nn::Conv2d>();
    convs.weight.push_back(c.weight);
    convs.bias.push_back(c.bias);
  }
  return convs;
}

at::Tensor padded_decoder_disparity(const std::vector<at::Tensor>& features, const DecoderConvolutions& convs,
                                    at::MemoryFormat format) {
  at::Tensor x = at::reflection_pad2d(features[4], {1, 1, 1, 1}).contiguous(format);
  size_t k = 0;
  for (int i = 4; i >= 0; --i) {
    at::Tensor y = at::conv2d(x, convs.weight[k], convs.bias[k]);
    ++k;
    at::elu_(y);
    const int64_t b = y.size(0), c = y.size(1), h = y.size(2), w = y.size(3);
    const at::Tensor* skip = i > 0 ? &features[static_cast<size_t>(i - 1)] : nullptr;
    at::Tensor joined = padded_buffer(y, c + (skip ? skip->size(1) : 0), 2 * h, 2 * w, format);
    inside(joined, 0, c).unflatten(2, {h, 2}).unflatten(4, {w, 2}).copy_(
        y.unsqueeze(3).unsqueeze(5).expand({b, c, h, 2, w, 2}));
    if (skip) inside(joined, c, skip->size(1)).copy_(*skip);
    mirror_border(joined);
    y = at::conv2d(joined, convs.weight[k], convs.bias[k]);
    ++k;
    x = padded_buffer(y, y.size(1), y.size(2), y.size(3), format);
    at::Tensor activated = inside(x, 0, y.size(1));
    if (format == at::MemoryFormat::ChannelsLast) {
      at::elu_out(activated, y);
    } else {  // ELU on the contiguous output, as the plain decoder: its vectorised rounding, bit for bit
      activated.copy_(at::elu_(y));
    }
    mirror_border(x);
  }
  return (kDisparityScale * at::sigmoid(at::conv2d(x, convs.weight[k], convs.bias[k])) + kDisparityMin).contiguous();
}

}  // namespace dcuprl

#include "depth_train/network_input.h"

#include <vector>

namespace dcuprl {

namespace F = torch::nn::functional;

torch::Tensor resize_images(const torch::Tensor& images, int64_t height, int64_t width) {
  torch::Tensor x = images.scalar_type() == torch::kByte ? images.to(torch::kFloat) / 255.0 : images;
  if (x.size(2) == height && x.size(3) == width) return x;
  const bool shrinking = height < x.size(2) || width < x.size(3);
  return F::interpolate(x, F::InterpolateFuncOptions()
                               .size(std::vector<int64_t>{height, width})
                               .mode(torch::kBilinear)
                               .align_corners(false)
                               .antialias(shrinking))
      .clamp(0.0, 1.0);
}

torch::Tensor resize_disparity(const torch::Tensor& disparity, int64_t height, int64_t width) {
  if (disparity.size(2) == height && disparity.size(3) == width) return disparity;
  return F::interpolate(disparity, F::InterpolateFuncOptions()
                                       .size(std::vector<int64_t>{height, width})
                                       .mode(torch::kBilinear)
                                       .align_corners(false));
}

torch::Tensor frame_disparity(const DisparityNetwork& network, const torch::Tensor& frames, int64_t height, int64_t width) {
  const torch::Tensor x = resize_images(frames, height, width);
  return resize_disparity(network(normalize_images(x.contiguous())), frames.size(2), frames.size(3));
}

torch::Tensor frame_disparity(DispResNet& disp, const torch::Tensor& frames, int64_t height, int64_t width) {
  return frame_disparity([&](const torch::Tensor& x) { return disp->forward(x)[0]; }, frames, height, width);
}

std::array<double, 9> resized_intrinsics(const std::array<double, 9>& K, int64_t frame_width, int64_t frame_height,
                                         int64_t width, int64_t height) {
  const double sx = static_cast<double>(width) / static_cast<double>(frame_width);
  const double sy = static_cast<double>(height) / static_cast<double>(frame_height);
  std::array<double, 9> out = K;
  for (int j = 0; j < 3; ++j) {
    out[static_cast<size_t>(j)] *= sx;      // row 0: fx, skew, cx
    out[static_cast<size_t>(3 + j)] *= sy;  // row 1: 0, fy, cy
  }
  return out;
}

}  // namespace dcuprl

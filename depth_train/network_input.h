// The depth network's input size (depth.width x depth.height) need not be the camera's: frames are resized
// to it on the way in and disparities back to the frame size on the way out, so a profile can train and fly
// a smaller network than the camera renders (the quick profile: 96 x 64 from 160 x 128 frames). With pixel
// centres at j + 0.5, resizing by s maps u to s u exactly, so the intrinsics scale by the same factors.
#pragma once
#include <torch/torch.h>

#include <array>
#include <cstdint>
#include <functional>

#include "depth_train/depth_networks.h"

namespace dcuprl {

// images [N,C,h,w] (uint8 or float 0..1) -> float [N,C,height,width] 0..1: bilinear, antialiased when
// shrinking (frames are textured: plain bilinear would alias); unchanged (as float) when the size matches.
torch::Tensor resize_images(const torch::Tensor& images, int64_t height, int64_t width);

// disparity [N,1,H,W] -> [N,1,height,width], bilinear (disparity, not depth: the decoder's own upsampling
// works on disparity, and depth edges stay sharp where a far and a near pixel meet).
torch::Tensor resize_disparity(const torch::Tensor& disparity, int64_t height, int64_t width);

// DispResNet's disparity for uint8 frames [N,3,h,w] (on the network's device) at the frame size: resized to
// the network input height x width, normalised, run, and the full-resolution disparity resized back. The
// one inference path of DepthModel and of the trainer's scale calibration. `network` maps the normalised
// input to its full-resolution disparity [N,1,height,width]: DispResNet's or the frozen graph's
// (depth_train/frozen_disp_net.h).
using DisparityNetwork = std::function<torch::Tensor(const torch::Tensor&)>;
torch::Tensor frame_disparity(const DisparityNetwork& network, const torch::Tensor& frames, int64_t height, int64_t width);
torch::Tensor frame_disparity(DispResNet& disp, const torch::Tensor& frames, int64_t height, int64_t width);

// Row-major 3 x 3 intrinsics of a frame_width x frame_height frame, for the frame resized to width x height.
std::array<double, 9> resized_intrinsics(const std::array<double, 9>& K, int64_t frame_width, int64_t frame_height,
                                         int64_t width, int64_t height);

}  // namespace dcuprl

// What the depth tests build their inputs from: pinhole intrinsics as the networks take them, and a
// rendered stage1 frame (RGB in 0..1 and ground-truth depth) at a known pose.
#pragma once
#include <torch/torch.h>

#include <vector>

#include "collect/world.h"

namespace dcuprl::testing {

// [batch, 3, 3] intrinsics of a pinhole camera with square pixels.
inline torch::Tensor intrinsics(double fx, double cx, double cy, int64_t batch = 1) {
  return torch::tensor({fx, 0.0, cx, 0.0, fx, cy, 0.0, 0.0, 1.0}, torch::kFloat).view({1, 3, 3}).repeat({batch, 1, 1});
}

struct RenderedFrame {
  torch::Tensor rgb;    // [1,3,H,W] in 0..1
  torch::Tensor depth;  // [1,1,H,W]
};

inline RenderedFrame render(const World& world, const VehicleState& s) {
  const PinholeCamera& cam = world.camera();
  std::vector<uint8_t> rgb(static_cast<size_t>(cam.width) * cam.height * 3);
  std::vector<float> depth(static_cast<size_t>(cam.width) * cam.height);
  world.render(s, rgb.data(), depth.data());
  RenderedFrame f;
  f.rgb = torch::from_blob(rgb.data(), {1, cam.height, cam.width, 3}, torch::kByte).permute({0, 3, 1, 2}).to(torch::kFloat) / 255.0;
  f.depth = torch::from_blob(depth.data(), {1, 1, cam.height, cam.width}, torch::kFloat).clone();
  return f;
}

}  // namespace dcuprl::testing

#include "depth_train/inverse_warp.h"

#include <cmath>

namespace dcuprl {

namespace F = torch::nn::functional;

torch::Tensor pose_vec_to_mat(const torch::Tensor& pose) {
  const torch::Tensor t = pose.slice(1, 0, 3).unsqueeze(2);
  const torch::Tensor rx = pose.select(1, 3), ry = pose.select(1, 4), rz = pose.select(1, 5);
  const torch::Tensor zeros = torch::zeros_like(rx), ones = torch::ones_like(rx);
  auto mat = [](std::initializer_list<torch::Tensor> v) { return torch::stack(std::vector<torch::Tensor>(v), 1).view({-1, 3, 3}); };
  const torch::Tensor Rx = mat({ones, zeros, zeros, zeros, rx.cos(), -rx.sin(), zeros, rx.sin(), rx.cos()});
  const torch::Tensor Ry = mat({ry.cos(), zeros, ry.sin(), zeros, ones, zeros, -ry.sin(), zeros, ry.cos()});
  const torch::Tensor Rz = mat({rz.cos(), -rz.sin(), zeros, rz.sin(), rz.cos(), zeros, zeros, zeros, ones});
  return torch::cat({Rx.bmm(Ry).bmm(Rz), t}, 2);
}

WarpResult inverse_warp(const torch::Tensor& ref_image, const torch::Tensor& tgt_depth, const torch::Tensor& ref_depth,
                        const torch::Tensor& pose, const torch::Tensor& K) {
  const int64_t B = tgt_depth.size(0), H = tgt_depth.size(2), W = tgt_depth.size(3);
  const auto options = tgt_depth.options();
  const torch::Tensor v = torch::arange(H, options).add(0.5).view({H, 1}).expand({H, W});
  const torch::Tensor u = torch::arange(W, options).add(0.5).view({1, W}).expand({H, W});
  const torch::Tensor pixels = torch::stack({u, v, torch::ones({H, W}, options)}, 0).view({1, 3, H * W});
  const torch::Tensor points = torch::linalg_inv(K).matmul(pixels) * tgt_depth.view({B, 1, H * W});  // [B,3,HW]
  const torch::Tensor Rt = pose_vec_to_mat(pose);
  const torch::Tensor moved = Rt.slice(2, 0, 3).bmm(points) + Rt.slice(2, 3, 4);
  const torch::Tensor projected = K.bmm(moved);
  const torch::Tensor z = projected.select(1, 2).clamp_min(1e-3);
  const torch::Tensor x_norm = 2.0 * projected.select(1, 0) / z / static_cast<double>(W) - 1.0;
  const torch::Tensor y_norm = 2.0 * projected.select(1, 1) / z / static_cast<double>(H) - 1.0;
  const torch::Tensor grid = torch::stack({x_norm, y_norm}, 2).view({B, H, W, 2});
  const auto sample = F::GridSampleFuncOptions().mode(torch::kBilinear).padding_mode(torch::kZeros).align_corners(false);
  WarpResult r;
  r.warped = F::grid_sample(ref_image, grid, sample);
  // Valid where the sample lies between the outermost pixel centres: in the half-pixel band beyond them
  // bilinear sampling blends with the zero padding (the reference's |x| <= 1 lets that band through).
  const double x_lim = 1.0 - 1.0 / static_cast<double>(W) + 1e-6, y_lim = 1.0 - 1.0 / static_cast<double>(H) + 1e-6;
  r.valid = (x_norm.abs() <= x_lim).logical_and(y_norm.abs() <= y_lim).to(options.dtype()).view({B, 1, H, W});
  r.computed_depth = moved.select(1, 2).clamp_min(1e-3).view({B, 1, H, W});
  if (ref_depth.defined()) r.projected_depth = F::grid_sample(ref_depth, grid, sample);
  return r;
}

std::array<double, 6> pose_vec_from_transform(const Eigen::Isometry3d& T) {
  const Eigen::Matrix3d R = T.linear();
  // R = Rx(a) Ry(b) Rz(c): R02 = sin b, R12 = -sin a cos b, R22 = cos a cos b, R01 = -cos b sin c, R00 = cos b cos c.
  const double b = std::asin(std::clamp(R(0, 2), -1.0, 1.0));
  const double a = std::atan2(-R(1, 2), R(2, 2));
  const double c = std::atan2(-R(0, 1), R(0, 0));
  return {T.translation().x(), T.translation().y(), T.translation().z(), a, b, c};
}

Eigen::Isometry3d transform_from_pose_vec(const std::array<double, 6>& p) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(p[3], Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(p[4], Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(p[5], Eigen::Vector3d::UnitZ()))
                   .toRotationMatrix();
  T.translation() = Eigen::Vector3d(p[0], p[1], p[2]);
  return T;
}

}  // namespace dcuprl

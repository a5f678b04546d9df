// Inverse warping (SC-SfMLearner's inverse_warp2) in the project's one convention: pixel (row i, col j)
// has its centre at u = j + 0.5, v = i + 0.5; sampling normalises x = 2u/W - 1, y = 2v/H - 1 and uses
// grid_sample with align_corners = false, so zero motion reproduces the image exactly.
//
// A target pixel with depth D back-projects to P = D K^-1 [u v 1]^T, moves to the reference camera as
// X' = R P + t (pose = T_ref<-tgt, R = Rx(rx) Ry(ry) Rz(rz)), and samples the reference image at K X'.
#pragma once
#include <torch/torch.h>

#include <array>

#include <Eigen/Geometry>

namespace dcuprl {

struct WarpResult {
  torch::Tensor warped;           // [B,C,H,W] reference image sampled at the projections
  torch::Tensor valid;            // [B,1,H,W] 1 where the projection falls between the reference's outermost
                                  // pixel centres (where sampling does not blend in the zero padding)
  torch::Tensor projected_depth;  // [B,1,H,W] reference depth sampled there
  torch::Tensor computed_depth;   // [B,1,H,W] z of X' (>= 1e-3)
};

// pose [B,6] (tx, ty, tz, rx, ry, rz) -> [B,3,4] [R | t]
torch::Tensor pose_vec_to_mat(const torch::Tensor& pose);
// K [B,3,3]; ref_depth may be undefined (then projected_depth is too).
WarpResult inverse_warp(const torch::Tensor& ref_image, const torch::Tensor& tgt_depth, const torch::Tensor& ref_depth,
                        const torch::Tensor& pose, const torch::Tensor& K);

// The 6-vector of a rigid transform, the inverse of pose_vec_to_mat (for ground-truth poses).
std::array<double, 6> pose_vec_from_transform(const Eigen::Isometry3d& T_ref_tgt);
// pose_vec_to_mat for one vector, in double.
Eigen::Isometry3d transform_from_pose_vec(const std::array<double, 6>& pose);

}  // namespace dcuprl

// The forward-facing pinhole camera (DESIGN.md conventions): optical frame x right, y down, z forward;
// pixel (row i, column j) has its centre at u = j + 0.5, v = i + 0.5; cx = W/2, cy = H/2; square pixels.
#pragma once
#include <array>

#include <Eigen/Geometry>

#include "collect/world_spec.h"

namespace dcuprl {

struct PinholeCamera {
  int width = 160, height = 128;
  double fx = 80, fy = 80, cx = 80, cy = 64;
  double far_m = 100;

  static PinholeCamera from_spec(const CameraSpec& spec);
  std::array<double, 9> K() const { return {fx, 0, cx, 0, fy, cy, 0, 0, 1}; }
  // Direction of the ray through a pixel centre in the optical frame, with z = 1 (so the ray parameter
  // at a hit is its z-depth).
  Eigen::Vector3d ray(int row, int col) const { return {(col + 0.5 - cx) / fx, (row + 0.5 - cy) / fy, 1.0}; }
};

// R_body_cam: camera optical axes in body coordinates (x forward, y left, z up).
inline Eigen::Matrix3d body_from_camera_rotation() {
  Eigen::Matrix3d R;
  R << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  return R;
}

}  // namespace dcuprl

// cam.txt of the KITTI layout holds intrinsics in SC-SfMLearner's convention: pixel column j sits at u = j
// (its pixel grid is arange(W)), where ours puts its centre at u = j + 0.5. The principal point moves by
// half a pixel between the two; the focal lengths do not.
#pragma once
#include <array>

namespace dcuprl {

inline std::array<double, 9> kitti_from_our_intrinsics(std::array<double, 9> K) {
  K[2] -= 0.5 * K[8];
  K[5] -= 0.5 * K[8];
  return K;
}

inline std::array<double, 9> our_from_kitti_intrinsics(std::array<double, 9> K) {
  K[2] += 0.5 * K[8];
  K[5] += 0.5 * K[8];
  return K;
}

}  // namespace dcuprl

// The picture of a depth prediction people look at: one row RGB | ground truth | prediction, depth
// colour-mapped near bright (10 m and beyond dark). depth_train eval writes a sheet of them, and depth
// training logs them to TensorBoard at each checkpoint.
#pragma once
#include <cstdint>

#include <opencv2/core.hpp>

namespace dcuprl {

cv::Mat colorize_depth(const float* depth, int width, int height);  // BGR
// rgb: H x W x 3 (RGB order); returns a BGR image of width 3 W.
cv::Mat depth_sample_row(const uint8_t* rgb, const float* ground_truth, const float* prediction, int width, int height);

}  // namespace dcuprl

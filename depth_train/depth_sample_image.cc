#include "depth_train/depth_sample_image.h"

#include <vector>

#include <opencv2/imgproc.hpp>

namespace dcuprl {

cv::Mat colorize_depth(const float* depth, int width, int height) {
  cv::Mat d(height, width, CV_32F, const_cast<float*>(depth)), d8, color;
  d.convertTo(d8, CV_8U, -255.0 / 10.0, 255.0);
  cv::applyColorMap(d8, color, cv::COLORMAP_INFERNO);
  return color;
}

cv::Mat depth_sample_row(const uint8_t* rgb, const float* ground_truth, const float* prediction, int width, int height) {
  cv::Mat rgb_mat(height, width, CV_8UC3, const_cast<uint8_t*>(rgb)), bgr, row;
  cv::cvtColor(rgb_mat, bgr, cv::COLOR_RGB2BGR);
  cv::hconcat(std::vector<cv::Mat>{bgr, colorize_depth(ground_truth, width, height), colorize_depth(prediction, width, height)}, row);
  return row;
}

}  // namespace dcuprl

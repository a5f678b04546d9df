#include "collect/observation.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace dcuprl {

void depth_observation(const float* depth, int width, int height, double far_m, int size, uint8_t* out) {
  cv::Mat obs(height, width, CV_8U);
  const float max_depth = static_cast<float>(kObservationMaxDepthM), units = 255.0f / max_depth;
  for (int i = 0; i < height * width; ++i) {
    const float d = depth[i];
    obs.data[i] = (!std::isfinite(d) || d >= far_m) ? 255 : static_cast<uint8_t>(std::lround(std::min(d, max_depth) * units));
  }
  cv::Mat resized(size, size, CV_8U, out);
  cv::resize(obs, resized, cv::Size(size, size), 0, 0, cv::INTER_AREA);
  if (resized.data != out) std::copy(resized.data, resized.data + size * size, out);
}

std::vector<uint8_t> depth_observation(const float* depth, int width, int height, double far_m, int size) {
  std::vector<uint8_t> out(static_cast<size_t>(size) * static_cast<size_t>(size));
  depth_observation(depth, width, height, far_m, size, out.data());
  return out;
}

void rgb_observation(const uint8_t* rgb, int width, int height, int size, uint8_t* out) {
  const cv::Mat image(height, width, CV_8UC3, const_cast<uint8_t*>(rgb));
  cv::Mat resized;
  cv::resize(image, resized, cv::Size(size, size), 0, 0, cv::INTER_AREA);
  const size_t plane = static_cast<size_t>(size) * static_cast<size_t>(size);
  for (size_t i = 0; i < plane; ++i) {
    for (size_t c = 0; c < 3; ++c) out[c * plane + i] = resized.data[3 * i + c];
  }
}

}  // namespace dcuprl

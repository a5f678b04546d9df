#include "collect/texture.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace dcuprl {

Texture Texture::from_rgb8(const uint8_t* rgb, int width, int height, std::string source) {
  if (width <= 0 || height <= 0) throw InputError(source + ": texture has no pixels");
  Texture t;
  t.source_ = std::move(source);
  Level base{width, height, std::vector<float>(static_cast<size_t>(width) * height * 3)};
  for (size_t i = 0; i < base.rgb.size(); ++i) base.rgb[i] = rgb[i] / 255.0f;
  t.levels_.push_back(std::move(base));
  // Box-filtered pyramid down to 1 texel; odd sizes take the floor and average the covered texels.
  while (t.levels_.back().width > 1 || t.levels_.back().height > 1) {
    const Level& src = t.levels_.back();
    Level dst{std::max(1, src.width / 2), std::max(1, src.height / 2), {}};
    dst.rgb.assign(static_cast<size_t>(dst.width) * dst.height * 3, 0.0f);
    const int fx = src.width / dst.width, fy = src.height / dst.height;
    for (int y = 0; y < dst.height; ++y) {
      for (int x = 0; x < dst.width; ++x) {
        for (int c = 0; c < 3; ++c) {
          float sum = 0;
          for (int dy = 0; dy < fy; ++dy) {
            for (int dx = 0; dx < fx; ++dx) sum += src.rgb[((y * fy + dy) * src.width + x * fx + dx) * 3 + c];
          }
          dst.rgb[(y * dst.width + x) * 3 + c] = sum / static_cast<float>(fx * fy);
        }
      }
    }
    t.levels_.push_back(std::move(dst));
  }
  return t;
}

Texture Texture::load(const std::string& path) {
  cv::Mat bgr = cv::imread(path, cv::IMREAD_COLOR);
  if (bgr.empty()) throw InputError(path + ": texture is missing or not a readable image");
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  if (!rgb.isContinuous()) rgb = rgb.clone();
  return from_rgb8(rgb.data, rgb.cols, rgb.rows, path);
}

void Texture::sample_level(const Level& level, float u, float v, float out[3]) const {
  // Texel centres at (i + 0.5) / width; image row 0 is v = 1.
  float x = (u - std::floor(u)) * level.width - 0.5f;
  float y = (1.0f - (v - std::floor(v))) * level.height - 0.5f;
  float x0f = std::floor(x), y0f = std::floor(y);
  float ax = x - x0f, ay = y - y0f;
  int x0 = static_cast<int>(x0f), y0 = static_cast<int>(y0f);
  auto wrap = [](int i, int n) { return ((i % n) + n) % n; };
  int xa = wrap(x0, level.width), xb = wrap(x0 + 1, level.width);
  int ya = wrap(y0, level.height), yb = wrap(y0 + 1, level.height);
  const float* p00 = &level.rgb[(ya * level.width + xa) * 3];
  const float* p01 = &level.rgb[(ya * level.width + xb) * 3];
  const float* p10 = &level.rgb[(yb * level.width + xa) * 3];
  const float* p11 = &level.rgb[(yb * level.width + xb) * 3];
  for (int c = 0; c < 3; ++c) {
    float top = p00[c] + ax * (p01[c] - p00[c]);
    float bottom = p10[c] + ax * (p11[c] - p10[c]);
    out[c] = top + ay * (bottom - top);
  }
}

void Texture::sample(float u, float v, float lod, float rgb_out[3]) const {
  const float max_level = static_cast<float>(levels_.size() - 1);
  lod = std::clamp(lod, 0.0f, max_level);
  int l0 = static_cast<int>(lod);
  float frac = lod - static_cast<float>(l0);
  sample_level(levels_[static_cast<size_t>(l0)], u, v, rgb_out);
  if (frac > 1e-3f && l0 + 1 < static_cast<int>(levels_.size())) {
    float upper[3];
    sample_level(levels_[static_cast<size_t>(l0 + 1)], u, v, upper);
    for (int c = 0; c < 3; ++c) rgb_out[c] += frac * (upper[c] - rgb_out[c]);
  }
}

}  // namespace dcuprl

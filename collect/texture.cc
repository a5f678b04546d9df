#include "collect/texture.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace dcuprl {

Texture Texture::from_rgb8(const uint8_t* rgb, int width, int height, std::string source) {
  if (width <= 0 || height <= 0) throw InputError(source + ": texture has no pixels");
  Texture t;
  t.source_ = std::move(source);
  Level base{width, height, std::vector<uint8_t>(static_cast<size_t>(width) * height * 4, 0)};
  for (size_t i = 0; i < static_cast<size_t>(width) * height; ++i) {
    for (int c = 0; c < 3; ++c) base.rgba[i * 4 + c] = rgb[i * 3 + c];
  }
  t.levels_.push_back(std::move(base));
  // Box-filtered pyramid down to 1 texel; odd sizes take the floor and average the covered texels.
  while (t.levels_.back().width > 1 || t.levels_.back().height > 1) {
    const Level& src = t.levels_.back();
    Level dst{std::max(1, src.width / 2), std::max(1, src.height / 2), {}};
    dst.rgba.assign(static_cast<size_t>(dst.width) * dst.height * 4, 0);
    const int fx = src.width / dst.width, fy = src.height / dst.height;
    for (int y = 0; y < dst.height; ++y) {
      for (int x = 0; x < dst.width; ++x) {
        for (int c = 0; c < 3; ++c) {
          float sum = 0;  // of bytes
          for (int dy = 0; dy < fy; ++dy) {
            for (int dx = 0; dx < fx; ++dx) sum += src.rgba[((y * fy + dy) * src.width + x * fx + dx) * 4 + c];
          }
          dst.rgba[(y * dst.width + x) * 4 + c] = static_cast<uint8_t>(sum / static_cast<float>(fx * fy) + 0.5f);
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
  // Texel centres at (i + 0.5) / width; image row 0 is v = 1. After wrapping u, v into [0, 1) the
  // neighbours are at most one texel outside the image, so wrapping needs a compare, not a modulo.
  const int w = level.width, h = level.height;
  const float x = (u - std::floor(u)) * static_cast<float>(w) - 0.5f;            // [-0.5, w - 0.5)
  const float y = (1.0f - (v - std::floor(v))) * static_cast<float>(h) - 0.5f;   // (-0.5, h - 0.5]
  const int x0 = static_cast<int>(x + 1.0f) - 1, y0 = static_cast<int>(y + 1.0f) - 1;  // floor, x + 1 > 0
  const float ax = x - static_cast<float>(x0), ay = y - static_cast<float>(y0);
  const int xa = x0 < 0 ? w - 1 : x0, xb = x0 + 1 >= w ? 0 : x0 + 1;
  const int ya = y0 < 0 ? h - 1 : (y0 >= h ? y0 - h : y0);
  const int yb = y0 + 1 >= h ? y0 + 1 - h : y0 + 1;
  const uint8_t* row_a = &level.rgba[static_cast<size_t>(ya) * w * 4];
  const uint8_t* row_b = &level.rgba[static_cast<size_t>(yb) * w * 4];
  constexpr float kByte = 1.0f / 255.0f;
#if defined(__SSE2__)
  const __m128i zero = _mm_setzero_si128();
  auto texel = [&](const uint8_t* p) {  // 4 bytes -> 4 floats
    int32_t bits;
    std::memcpy(&bits, p, 4);
    const __m128i bytes = _mm_cvtsi32_si128(bits);
    return _mm_cvtepi32_ps(_mm_unpacklo_epi16(_mm_unpacklo_epi8(bytes, zero), zero));
  };
  const __m128 p00 = texel(row_a + xa * 4), p01 = texel(row_a + xb * 4);
  const __m128 p10 = texel(row_b + xa * 4), p11 = texel(row_b + xb * 4);
  const __m128 vx = _mm_set1_ps(ax), vy = _mm_set1_ps(ay);
  const __m128 top = _mm_add_ps(p00, _mm_mul_ps(vx, _mm_sub_ps(p01, p00)));
  const __m128 bottom = _mm_add_ps(p10, _mm_mul_ps(vx, _mm_sub_ps(p11, p10)));
  alignas(16) float result[4];
  _mm_store_ps(result, _mm_mul_ps(_mm_add_ps(top, _mm_mul_ps(vy, _mm_sub_ps(bottom, top))), _mm_set1_ps(kByte)));
  out[0] = result[0];
  out[1] = result[1];
  out[2] = result[2];
#else
  const uint8_t *p00 = row_a + xa * 4, *p01 = row_a + xb * 4, *p10 = row_b + xa * 4, *p11 = row_b + xb * 4;
  for (int c = 0; c < 3; ++c) {
    const float top = p00[c] + ax * (p01[c] - p00[c]);
    const float bottom = p10[c] + ax * (p11[c] - p10[c]);
    out[c] = (top + ay * (bottom - top)) * kByte;
  }
#endif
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

// An RGB texture with a mip pyramid and wrap-around addressing. Sampling is trilinear: bilinear within
// the two levels nearest the pixel footprint, blended. Magnified or minified textures both stay smooth,
// which the photometric losses of the depth network rely on (aliased texels would flicker between frames).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace dcuprl {

class Texture {
 public:
  // rgb: row-major, row 0 at the top of the image.
  static Texture from_rgb8(const uint8_t* rgb, int width, int height, std::string source);
  static Texture load(const std::string& path);  // PNG/JPEG via OpenCV; InputError naming the file

  int width() const { return levels_.front().width; }
  int height() const { return levels_.front().height; }
  const std::string& source() const { return source_; }

  // uv with origin bottom-left, any range (wraps). lod: log2 of the footprint in level-0 texels.
  void sample(float u, float v, float lod, float rgb_out[3]) const;

 private:
  struct Level {
    int width, height;
    std::vector<uint8_t> rgba;  // alpha unused: four bytes a texel make one load, and a quarter of the
                                // cache footprint of floats (sampling is bound by cache misses)
  };
  void sample_level(const Level& level, float u, float v, float out[3]) const;

  std::vector<Level> levels_;
  std::string source_;
};

}  // namespace dcuprl

#include "collect/texture_synth.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/rng.h"

namespace dcuprl {
namespace {

// Value noise on a periodic lattice, so that the texture tiles.
class PeriodicNoise {
 public:
  PeriodicNoise(uint64_t seed, int period) : period_(period), values_(static_cast<size_t>(period) * period) {
    Rng rng(seed);
    for (float& v : values_) v = static_cast<float>(rng.uniform());
  }
  float at(float x, float y) const {  // x, y in lattice units
    int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
    float fx = x - x0, fy = y - y0;
    fx = fx * fx * (3 - 2 * fx);
    fy = fy * fy * (3 - 2 * fy);
    auto v = [&](int i, int j) {
      return values_[static_cast<size_t>(((j % period_ + period_) % period_) * period_ + (i % period_ + period_) % period_)];
    };
    float a = v(x0, y0) + fx * (v(x0 + 1, y0) - v(x0, y0));
    float b = v(x0, y0 + 1) + fx * (v(x0 + 1, y0 + 1) - v(x0, y0 + 1));
    return a + fy * (b - a);
  }

 private:
  int period_;
  std::vector<float> values_;
};

// Fractal sum of octaves, each with a lattice period that divides the texture: tiles seamlessly.
float fbm(const std::vector<PeriodicNoise>& octaves, float u, float v) {
  float sum = 0, amp = 0.5f, norm = 0;
  int period = 4;
  for (const auto& octave : octaves) {
    sum += amp * octave.at(u * period, v * period);
    norm += amp;
    amp *= 0.55f;
    period *= 2;
  }
  return sum / norm;
}

float hash01(uint64_t seed, int i, int j) {
  return static_cast<float>(Rng(derive_seed(seed, "cell", static_cast<uint64_t>(i) * 7919u + static_cast<uint64_t>(j))).uniform());
}

}  // namespace

TexturePattern texture_pattern_from_name(const std::string& name) {
  if (name == "noise") return TexturePattern::noise;
  if (name == "bricks") return TexturePattern::bricks;
  if (name == "tiles") return TexturePattern::tiles;
  if (name == "planks") return TexturePattern::planks;
  if (name == "blotches") return TexturePattern::blotches;
  if (name == "checker") return TexturePattern::checker;
  throw InputError("unknown texture pattern '" + name + "' (noise, bricks, tiles, planks, blotches, checker)");
}

std::vector<uint8_t> synthesize_texture(const TextureRecipe& r, int size) {
  std::vector<PeriodicNoise> octaves;
  for (int o = 0, period = 4; o < 6; ++o, period *= 2) octaves.emplace_back(derive_seed(r.seed, "octave", o), period);
  std::vector<uint8_t> out(static_cast<size_t>(size) * size * 3);
  const int cells = std::max(1, r.cells);
  for (int y = 0; y < size; ++y) {
    for (int x = 0; x < size; ++x) {
      const float u = (x + 0.5f) / size, v = (y + 0.5f) / size;
      const float grain = fbm(octaves, u, v);
      float mix = grain;   // 0: colour a, 1: colour b
      float shade = 1.0f;  // mortar lines, plank seams
      switch (r.pattern) {
        case TexturePattern::noise:
          break;
        case TexturePattern::blotches:
          mix = std::clamp((grain - 0.42f) * 6.0f, 0.0f, 1.0f);
          break;
        case TexturePattern::checker: {
          int cx = static_cast<int>(u * cells), cy = static_cast<int>(v * cells);
          mix = 0.75f * static_cast<float>((cx + cy) % 2) + 0.25f * grain;
          break;
        }
        case TexturePattern::bricks:
        case TexturePattern::tiles: {
          const int rows = cells * 2;
          float row_f = v * rows;
          int row = static_cast<int>(row_f);
          float offset = (r.pattern == TexturePattern::bricks && row % 2) ? 0.5f : 0.0f;
          float col_f = u * cells + offset;
          int col = static_cast<int>(std::floor(col_f));
          float fx = col_f - col, fy = row_f - row;
          float edge = std::min({fx, 1 - fx, (fy) * 0.5f, (1 - fy) * 0.5f});
          shade = edge < 0.04f ? 0.45f : 1.0f;
          mix = 0.6f * hash01(r.seed, (col % cells + cells) % cells, row) + 0.4f * grain;
          break;
        }
        case TexturePattern::planks: {
          float col_f = u * cells;
          int col = static_cast<int>(col_f);
          float fx = col_f - col;
          shade = (fx < 0.03f || fx > 0.97f) ? 0.5f : 1.0f;
          float rings = 0.5f + 0.5f * std::sin(2.0f * static_cast<float>(M_PI) * (v * 6 + 3 * grain + hash01(r.seed, col, 0) * 4));
          mix = 0.5f * rings + 0.5f * hash01(r.seed, col, 1);
          break;
        }
      }
      float detail = 0.85f + 0.3f * octaves.back().at(u * 128, v * 128);  // fine grain at every pattern
      for (int c = 0; c < 3; ++c) {
        float value = (r.color_a[c] + mix * (r.color_b[c] - r.color_a[c])) * shade * detail;
        out[(static_cast<size_t>(y) * size + x) * 3 + c] = static_cast<uint8_t>(std::clamp(value, 0.0f, 1.0f) * 255.0f + 0.5f);
      }
    }
  }
  return out;
}

TextureRecipe random_texture_recipe(uint64_t seed) {
  Rng rng(derive_seed(seed, "texture_recipe"));
  TextureRecipe r;
  r.seed = seed;
  r.pattern = static_cast<TexturePattern>(rng.uniform_int(6));
  r.cells = 2 + static_cast<int>(rng.uniform_int(6));
  for (int c = 0; c < 3; ++c) {
    r.color_a[c] = static_cast<float>(rng.uniform(0.25, 0.95));
    r.color_b[c] = static_cast<float>(rng.uniform(0.05, 0.6));
  }
  return r;
}

}  // namespace dcuprl

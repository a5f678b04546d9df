// Procedural, seamlessly tiling textures with detail at several scales (fractal noise, bricks, tiles,
// planks, blotches), so that every surface gives the photometric losses something to match. Used by
// tools/make_world_assets for the shipped worlds and by procedural worlds at load time.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace dcuprl {

enum class TexturePattern { noise, bricks, tiles, planks, blotches, checker };

struct TextureRecipe {
  TexturePattern pattern = TexturePattern::noise;
  uint64_t seed = 0;
  float color_a[3] = {0.6f, 0.6f, 0.6f};  // 0..1
  float color_b[3] = {0.3f, 0.3f, 0.3f};
  int cells = 4;  // bricks/tiles/checker per texture side
};

// RGB, row-major, size x size.
std::vector<uint8_t> synthesize_texture(const TextureRecipe& recipe, int size);
TexturePattern texture_pattern_from_name(const std::string& name);  // InputError for unknown names
// A recipe with random pattern and colours, drawn from seed (for procedural worlds).
TextureRecipe random_texture_recipe(uint64_t seed);

}  // namespace dcuprl

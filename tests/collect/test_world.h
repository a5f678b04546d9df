// Small analytic worlds built in memory for the simulator tests.
#pragma once
#include <memory>
#include <vector>

#include "collect/mesh_primitives.h"
#include "collect/texture_synth.h"
#include "collect/world.h"
#include "core/config.h"

namespace dcuprl::testing {

inline WorldSpec default_spec(const std::string& name) {
  WorldSpec spec;
  spec.name = name;
  spec.source = name;
  read_world_settings(Config(), spec);
  return spec;
}

inline Texture test_texture(uint64_t seed) {
  TextureRecipe recipe;
  recipe.pattern = TexturePattern::bricks;
  recipe.seed = seed;
  std::vector<uint8_t> rgb = synthesize_texture(recipe, 64);
  return Texture::from_rgb8(rgb.data(), 64, 64, "test");
}

inline TriangleMesh obstacle(TriangleMesh m, const std::string& name, int texture = -1) {
  m.name = name;
  m.obstacle = true;
  m.texture = texture;
  return m;
}

// A wall whose face towards the origin is the plane x = face_x, 40 x 40 m (z from -20 to 20).
inline TriangleMesh wall_at(float face_x) {
  return obstacle(make_box({face_x + 0.1f, 0, 0}, {0.2f, 40, 40}, 0, 2), "wall", 0);
}

inline std::shared_ptr<const World> world_of(std::vector<TriangleMesh> meshes, WorldSpec spec = default_spec("test")) {
  std::vector<Texture> textures;
  textures.push_back(test_texture(1));
  return World::from_parts(std::move(spec), std::move(meshes), std::move(textures), "test");
}

}  // namespace dcuprl::testing

#include "collect/procedural_world.h"

#include <cmath>

#include "collect/mesh_primitives.h"
#include "collect/texture_synth.h"
#include "collect/world.h"
#include "core/config.h"
#include "core/rng.h"
#include "core/sha256.h"

namespace dcuprl {
namespace {

constexpr float kWallHeight = 5.0f, kWallThickness = 0.2f, kMinPassage = 1.6f;
constexpr int kTextureSize = 256;

struct Footprint {
  Eigen::Vector2f centre;
  float radius;  // bounding circle
};

}  // namespace

std::shared_ptr<const World> build_procedural_world(uint64_t seed, const RewardEdit& reward_edit) {
  Rng rng(derive_seed(seed, "procedural_world"));
  WorldSpec spec;
  spec.name = "procedural:" + std::to_string(seed);
  spec.source = spec.name;
  read_world_settings(Config(), spec);  // defaults of every section
  if (reward_edit) reward_edit(spec.reward);
  check_crash_clearance_encloses_airframe(spec, spec.source);

  const float half = static_cast<float>(rng.uniform(4.0, 7.0));  // inner half-size of the arena
  std::vector<Texture> textures;
  auto new_texture = [&](uint64_t index) {
    TextureRecipe recipe = random_texture_recipe(derive_seed(seed, "texture", index));
    std::vector<uint8_t> pixels = synthesize_texture(recipe, kTextureSize);
    textures.push_back(Texture::from_rgb8(pixels.data(), kTextureSize, kTextureSize, spec.name));
    return static_cast<int>(textures.size() - 1);
  };

  std::vector<TriangleMesh> meshes;
  auto add = [&](TriangleMesh m, const std::string& name, bool obstacle, int texture) {
    m.name = name;
    m.obstacle = obstacle;
    m.texture = texture;
    m.color = {1, 1, 1};
    meshes.push_back(std::move(m));
  };
  const float tile = static_cast<float>(rng.uniform(1.0, 3.0));
  add(make_plane(0, 0, 2 * half + 1, 2 * half + 1, 0, true, tile), "floor", false, new_texture(0));
  const int wall_texture = new_texture(1);
  const float c = half + kWallThickness / 2, len = 2 * half + 2 * kWallThickness;
  add(make_box({c, 0, kWallHeight / 2}, {kWallThickness, len, kWallHeight}, 0, tile), "wall_east", true, wall_texture);
  add(make_box({-c, 0, kWallHeight / 2}, {kWallThickness, len, kWallHeight}, 0, tile), "wall_west", true, wall_texture);
  add(make_box({0, c, kWallHeight / 2}, {len, kWallThickness, kWallHeight}, 0, tile), "wall_north", true, wall_texture);
  add(make_box({0, -c, kWallHeight / 2}, {len, kWallThickness, kWallHeight}, 0, tile), "wall_south", true, wall_texture);

  // Spawn first, then obstacles that keep passages of kMinPassage to everything placed so far.
  const float spawn_margin = 1.5f;
  Eigen::Vector2f spawn(static_cast<float>(rng.uniform(-half + spawn_margin, half - spawn_margin)),
                        static_cast<float>(rng.uniform(-half + spawn_margin, half - spawn_margin)));
  spec.spawn.position = {spawn.x(), spawn.y(), spec.vehicle.altitude_m};
  spec.spawn.yaw_rad = rng.uniform(-M_PI, M_PI);
  std::vector<Footprint> placed = {{spawn, 0.0f}};  // no surface within kMinPassage of the spawn
  const int wanted = 3 + static_cast<int>(rng.uniform_int(10));
  const int obstacle_textures = 2 + static_cast<int>(rng.uniform_int(3));
  std::vector<int> texture_ids;
  for (int i = 0; i < obstacle_textures; ++i) texture_ids.push_back(new_texture(2 + static_cast<uint64_t>(i)));
  int count = 0;
  for (int attempt = 0; attempt < 400 && count < wanted; ++attempt) {
    const float r = static_cast<float>(rng.uniform(0.3, 1.0));
    const float lim = half - kMinPassage - r;
    if (lim <= 0) continue;
    Eigen::Vector2f centre(static_cast<float>(rng.uniform(-lim, lim)), static_cast<float>(rng.uniform(-lim, lim)));
    bool clear = true;
    for (const Footprint& f : placed) clear = clear && (centre - f.centre).norm() >= r + f.radius + kMinPassage;
    if (!clear) continue;
    placed.push_back({centre, r});
    const int shape = static_cast<int>(rng.uniform_int(3));
    const int texture = texture_ids[rng.uniform_int(texture_ids.size())];
    const std::string name = "obstacle_" + std::to_string(count);
    if (shape == 0) {
      add(make_cylinder(centre, r, 0, kWallHeight, 64, tile), name, true, texture);
    } else if (shape == 1) {
      // A box inscribed in the bounding circle.
      const float angle = static_cast<float>(rng.uniform(0, M_PI));
      const float aspect = static_cast<float>(rng.uniform(0.3, 1.0));
      const float hx = r / std::sqrt(1 + aspect * aspect), hy = hx * aspect;
      add(make_box({centre.x(), centre.y(), kWallHeight / 2}, {2 * hx, 2 * hy, kWallHeight}, angle, tile), name, true,
          texture);
    } else {
      const int sides = 3 + static_cast<int>(rng.uniform_int(4));
      add(make_prism(regular_polygon(centre, r, sides, static_cast<float>(rng.uniform(0, M_PI))), 0, kWallHeight, tile),
          name, true, texture);
    }
    ++count;
  }
  return World::from_parts(std::move(spec), std::move(meshes), std::move(textures),
                           sha256_hex("dcuprl.procedural_world.v1:" + std::to_string(seed)));
}

}  // namespace dcuprl

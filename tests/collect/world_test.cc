#include "collect/world.h"

#include <gtest/gtest.h>

#include <assimp/Exporter.hpp>
#include <assimp/Importer.hpp>
#include <assimp/scene.h>

#include <filesystem>
#include <fstream>
#include <limits>

#include "collect/mesh_distance.h"
#include "collect/mesh_primitives.h"
#include "collect/obj_writer.h"
#include "core/build_info.h"
#include "core/config.h"
#include "core/error.h"

namespace fs = std::filesystem;
using namespace dcuprl;

namespace {

std::string world_error(const std::string& name) {
  try {
    World::load(name);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// A one-mesh world folder: a textured wall in front of the start, written as OBJ.
fs::path write_small_world(const std::string& folder_name, const std::string& extra_yaml = "",
                           bool with_texture = true) {
  fs::path dir = fs::path(DCUPRL_TEST_TMP) / folder_name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  TriangleMesh wall = make_box({0.1f, 0, 2.5f}, {0.2f, 20, 5}, 0, 2);
  write_obj((dir / "wall.obj").string(), wall, with_texture ? "wall.png" : "");
  fs::copy_file(fs::path(assets_dir()) / "worlds/stage1/textures/wall_bricks.png", dir / "wall.png");
  std::ofstream(dir / "world.yaml") << "format: dcuprl.world\nversion: 1\nname: small\nmeshes:\n"
                                       "  - {name: wall, file: wall.obj, obstacle: true, position: [3, 0, 0]}\n"
                                       "spawn: {position: [0, 0, 2], yaw_noise_rad: 0, position_noise_m: 0}\n"
                                    << extra_yaml;
  return dir;
}

}  // namespace

TEST(World, Stage1HasTheDesignedObstacles) {
  auto world = World::load("stage1");
  int obstacles = 0;
  for (const auto& m : world->meshes()) obstacles += m.obstacle;
  EXPECT_EQ(obstacles, 8);  // four walls, four cylinders
  // Start (3.6, -2.6) to the cylinder axis at (2, -2) minus r = 0.6 (128 facets: within 2e-4 m).
  const double expected = std::hypot(1.6, 0.6) - 0.6;
  EXPECT_NEAR(world->clearance({3.6, -2.6, 2.0}).clearance_m, expected, 2e-4);
  // Inner wall faces at +-4.9 m.
  EXPECT_NEAR(world->clearance({4.0, 0.0, 2.0}).clearance_m, 0.9, 1e-6);
  EXPECT_NEAR(world->camera().fx, 80.0, 1e-9);
  EXPECT_EQ(world->camera().width, 160);
}

TEST(World, Stage2LeavesPassagesOfAtLeast1_6m) {
  auto world = World::load("stage2");
  std::vector<int> ids;
  for (size_t i = 0; i < world->meshes().size(); ++i) {
    if (world->meshes()[i].obstacle) ids.push_back(static_cast<int>(i));
  }
  EXPECT_GE(ids.size(), 4u + 4u + 8u);
  const MeshDistances gaps(world->meshes());
  for (size_t a = 0; a < ids.size(); ++a) {
    for (size_t b = a + 1; b < ids.size(); ++b) {
      const double gap = gaps.between(static_cast<size_t>(ids[a]), static_cast<size_t>(ids[b]));
      EXPECT_TRUE(gap < 1e-3 || gap >= 1.6) << world->meshes()[ids[a]].name << " - " << world->meshes()[ids[b]].name
                                            << ": " << gap;
    }
  }
}

TEST(World, ProceduralWorldsAreReproducibleAndDistinct) {
  auto a = World::load("procedural:12"), b = World::load("procedural:12"), c = World::load("procedural:13");
  EXPECT_EQ(a->sha256(), b->sha256());
  EXPECT_NE(a->sha256(), c->sha256());
  ASSERT_EQ(a->meshes().size(), b->meshes().size());
  EXPECT_EQ(a->meshes().back().positions, b->meshes().back().positions);
  const auto& sp = a->spec().spawn;
  EXPECT_GE(a->clearance(sp.position).clearance_m, 1.6 - 1e-6);
}

TEST(World, LoadsGltfThroughAssimp) {
  fs::path dir = write_small_world("gltf_world");
  // Convert the OBJ to glTF 2 with assimp's exporter, then point the world at the glTF file.
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile((dir / "wall.obj").string(), 0);
  ASSERT_NE(scene, nullptr);
  Assimp::Exporter exporter;
  ASSERT_EQ(exporter.Export(scene, "gltf2", (dir / "wall.gltf").string()), AI_SUCCESS) << exporter.GetErrorString();
  std::ofstream(dir / "world.yaml") << "format: dcuprl.world\nversion: 1\nname: gltf\nmeshes:\n"
                                       "  - {name: wall, file: wall.gltf, obstacle: true, position: [3, 0, 0]}\n"
                                       "spawn: {position: [0, 0, 2], yaw_noise_rad: 0, position_noise_m: 0}\n";
  auto world = World::load((dir / "world.yaml").string());
  ASSERT_EQ(world->meshes().size(), 1u);
  EXPECT_GE(world->meshes()[0].texture, 0) << "the glTF material's texture was not found";
  EXPECT_NEAR(world->clearance({0, 0, 2}).clearance_m, 3.0, 1e-5);
  std::vector<uint8_t> rgb(160 * 128 * 3);
  std::vector<float> depth(160 * 128);
  world->render({0, 0, 2, 0}, rgb.data(), depth.data());
  EXPECT_NEAR(depth[64 * 160 + 80], 3.0, 1e-3);
}

TEST(World, BadWorldsNameTheCulprit) {
  EXPECT_NE(world_error("stage9").find("unknown world 'stage9'"), std::string::npos);
  EXPECT_NE(world_error("stage9").find("stage1"), std::string::npos);  // lists what exists
  EXPECT_NE(world_error("procedural:x").find("procedural:x"), std::string::npos);

  fs::path dir = write_small_world("missing_mesh");
  fs::remove(dir / "wall.obj");
  std::string msg = world_error(dir.string());
  EXPECT_NE(msg.find("wall.obj"), std::string::npos) << msg;
  EXPECT_NE(msg.find("meshes[0]"), std::string::npos) << msg;

  dir = write_small_world("missing_texture");
  fs::remove(dir / "wall.png");
  msg = world_error(dir.string());
  EXPECT_NE(msg.find("wall.png"), std::string::npos) << msg;
  EXPECT_NE(msg.find("texture"), std::string::npos) << msg;

  dir = write_small_world("unknown_key", "camera: {width: 160, hfov: 90}\n");
  msg = world_error(dir.string());
  EXPECT_NE(msg.find("camera.hfov"), std::string::npos) << msg;
  EXPECT_NE(msg.find("world.yaml"), std::string::npos) << msg;

  dir = write_small_world("bad_value", "vehicle: {dt_s: fast}\n");
  msg = world_error(dir.string());
  EXPECT_NE(msg.find("vehicle.dt_s"), std::string::npos) << msg;

  dir = write_small_world("corrupt_texture");
  std::ofstream(dir / "wall.png") << "not a png";
  msg = world_error(dir.string());
  EXPECT_NE(msg.find("wall.png"), std::string::npos) << msg;

  // A vertex that is not finite or absurdly far (1e7 m) is named by file, mesh and vertex, not rendered as
  // a hole or a sliver across the world (OBJ text cannot hold a NaN through assimp; glTF buffers can).
  dir = write_small_world("far_vertex", "", false);
  std::ofstream(dir / "wall.obj") << "v 0 0 0\nv 1 0 0\nv 0 1e7 1\nf 1 2 3\n";
  msg = world_error(dir.string());
  EXPECT_NE(msg.find("wall.obj"), std::string::npos) << msg;
  EXPECT_NE(msg.find("vertex 2"), std::string::npos) << msg;

  // Texture coordinates that are not finite (a glTF buffer can hold a NaN; OBJ text cannot through
  // assimp) are named too, not sampled as garbage.
  {
    dir = write_small_world("nan_uv");
    Assimp::Importer importer;
    const aiScene* scene = importer.ReadFile((dir / "wall.obj").string(), 0);
    ASSERT_NE(scene, nullptr);
    ASSERT_TRUE(scene->mMeshes[0]->HasTextureCoords(0));
    scene->mMeshes[0]->mTextureCoords[0][1].x = std::numeric_limits<float>::quiet_NaN();
    Assimp::Exporter exporter;
    ASSERT_EQ(exporter.Export(scene, "gltf2", (dir / "wall.gltf").string()), AI_SUCCESS) << exporter.GetErrorString();
    std::ofstream(dir / "world.yaml") << "format: dcuprl.world\nversion: 1\nname: nan_uv\nmeshes:\n"
                                         "  - {name: wall, file: wall.gltf, obstacle: true, position: [3, 0, 0]}\n"
                                         "spawn: {position: [0, 0, 2], yaw_noise_rad: 0, position_noise_m: 0}\n";
    msg = world_error(dir.string());
    EXPECT_NE(msg.find("wall.gltf"), std::string::npos) << msg;
    EXPECT_NE(msg.find("texture coordinates must be finite"), std::string::npos) << msg;
  }

  // A mesh file without geometry gets a reason, not assimp's empty error string.
  dir = write_small_world("no_geometry", "", false);
  std::ofstream(dir / "wall.obj") << "# nothing here\n";
  msg = world_error(dir.string());
  ASSERT_FALSE(msg.empty());
  EXPECT_NE(msg.find("wall.obj"), std::string::npos) << msg;
  const std::string bare = "cannot load mesh: ";
  EXPECT_FALSE(msg.size() >= bare.size() && msg.compare(msg.size() - bare.size(), bare.size(), bare) == 0) << msg;
}

// Every number of a world file has a stated range: out of it, an error names the file, the key and the
// value (one field of each section; the world file's own NaN and inf are the config's errors).
TEST(World, NumbersOutOfTheirRangeNameFileKeyAndValue) {
  const std::pair<std::string, std::string> cases[] = {
      {"spawn: {position: [0, 0, 2], position_noise_m: -1}\n", "spawn.position_noise_m"},
      {"camera: {far_m: 0}\n", "camera.far_m"},
      {"vehicle: {max_linear_m_s: -0.2}\n", "vehicle.max_linear_m_s"},
      {"vehicle: {collision_box_m: [0.47, 0, 0.09]}\n", "vehicle.collision_box_m[1]"},
      {"reward: {crash_clearance_m: 1e9}\n", "reward.crash_clearance_m"},
      {"render: {ambient: 3}\n", "render.ambient"},
      {"render: {light_dir: [0, 0, 0]}\n", "render.light_dir"},
      {"episode: {max_steps: 0}\n", "episode.max_steps"},
      {"vehicle: {dt_s: .nan}\n", "vehicle.dt_s"},
      {"spawn: {position: [0, .inf, 2]}\n", "spawn.position"},
  };
  int k = 0;
  for (const auto& [yaml, key] : cases) {
    // The small world's own spawn line comes first; a later spawn key is a duplicate, so spawn cases
    // rewrite the file whole.
    fs::path dir = write_small_world("range_" + std::to_string(k++), yaml.rfind("spawn", 0) == 0 ? "" : yaml);
    if (yaml.rfind("spawn", 0) == 0) {
      std::ofstream(dir / "world.yaml") << "format: dcuprl.world\nversion: 1\nname: small\nmeshes:\n"
                                           "  - {name: wall, file: wall.obj, obstacle: true, position: [3, 0, 0]}\n"
                                        << yaml;
    }
    const std::string msg = world_error(dir.string());
    EXPECT_NE(msg.find(key), std::string::npos) << yaml << " -> " << msg;
    EXPECT_NE(msg.find("world.yaml"), std::string::npos) << yaml << " -> " << msg;
  }
}

// The crash sphere (reward.crash_clearance_m around the centre) must hold the airframe's box.
TEST(World, TheCrashClearanceMustEncloseTheAirframe) {
  fs::path dir = write_small_world("airframe", "vehicle: {collision_box_m: [1.2, 1.2, 0.1]}\n");
  const std::string msg = world_error(dir.string());
  EXPECT_NE(msg.find("reward.crash_clearance_m"), std::string::npos) << msg;
  EXPECT_NE(msg.find("vehicle.collision_box_m"), std::string::npos) << msg;
  EXPECT_NE(msg.find("world.yaml"), std::string::npos) << msg;
  dir = write_small_world("airframe_fits", "vehicle: {collision_box_m: [0.8, 0.8, 0.1]}\n");
  EXPECT_EQ(world_error(dir.string()), "");  // half-diagonal 0.57 m inside 0.62 m
  // Also when a profile's reward edit sets the clearance.
  const Config profile = Config::from_text("rl:\n  reward: {crash_clearance_m: 0.2}\n", "quick.yaml");
  try {
    World::load("stage1", profile_reward_edit(profile));
    FAIL() << "a crash clearance inside the airframe was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("reward.crash_clearance_m"), std::string::npos) << e.what();
  }
}

TEST(World, AProfileRewardReplacesTheWorldsKeyByKey) {
  Config profile = Config::from_text("rl:\n  reward: {kind: speed, crash: -2.5}\n", "quick.yaml");
  auto world = World::load("stage1", profile_reward_edit(profile));
  EXPECT_EQ(world->spec().reward.kind, "speed");
  EXPECT_DOUBLE_EQ(world->spec().reward.crash_reward, -2.5);
  EXPECT_DOUBLE_EQ(world->spec().reward.step_reward, 0.01);          // the world's, not overridden
  EXPECT_DOUBLE_EQ(world->spec().reward.crash_clearance_m, 0.62);
  EXPECT_EQ(World::load("stage1")->spec().reward.kind, "paper");     // without the profile, the world's own
  EXPECT_FALSE(profile_reward_edit(Config::from_text("rl: {steps: 5}\n", "p.yaml")));
  try {
    profile_reward_edit(Config::from_text("rl:\n  reward: {kind: fast}\n", "p.yaml"));
    FAIL() << "an unknown reward kind was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("p.yaml: rl.reward.kind"), std::string::npos) << e.what();
  }
}

#include "collect/world.h"

#include <filesystem>
#include <map>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "collect/asset_loader.h"
#include "collect/procedural_world.h"
#include "core/build_info.h"
#include "core/config.h"
#include "core/error.h"
#include "core/sha256.h"

namespace fs = std::filesystem;

namespace dcuprl {
namespace {

Texture decode_embedded(const std::vector<uint8_t>& bytes, const std::string& source) {
  cv::Mat bgr = cv::imdecode(bytes, cv::IMREAD_COLOR);
  if (bgr.empty()) throw InputError(source + ": embedded texture cannot be decoded");
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  return Texture::from_rgb8(rgb.data, rgb.cols, rgb.rows, source);
}

std::shared_ptr<const World> load_world_file(const std::string& world_file, const std::string& display_name,
                                             const RewardEdit& reward_edit) {
  const std::string folder = fs::path(world_file).parent_path().string();
  Config file = Config::load_file(world_file);
  WorldSpec spec = parse_world_spec(file, folder);
  if (reward_edit) reward_edit(spec.reward);
  check_crash_clearance_encloses_airframe(spec, world_file);
  std::vector<TriangleMesh> meshes;
  std::vector<Texture> textures;
  std::map<std::string, int> texture_index;
  std::string identity = sha256_file(world_file);
  auto add_texture = [&](const std::string& path, const std::string& context) {
    auto it = texture_index.find(path);
    if (it != texture_index.end()) return it->second;
    if (!fs::exists(path)) throw InputError(context + ": " + path + ": texture file is missing");
    try {
      textures.push_back(Texture::load(path));
    } catch (const InputError& e) {
      throw InputError(context + ": " + e.what());
    }
    identity += sha256_file(path);
    texture_index[path] = static_cast<int>(textures.size() - 1);
    return texture_index[path];
  };
  for (size_t i = 0; i < spec.meshes.size(); ++i) {
    const MeshEntry& entry = spec.meshes[i];
    const std::string context = world_file + ": meshes[" + std::to_string(i) + "] (" + entry.name + ")";
    const std::string path = (fs::path(folder) / entry.file).lexically_normal().string();
    Eigen::Affine3d world_from_file = Eigen::Translation3d(entry.position) *
                                      Eigen::AngleAxisd(entry.yaw_rad, Eigen::Vector3d::UnitZ()) *
                                      Eigen::Scaling(entry.scale);
    std::vector<LoadedMesh> loaded = load_mesh_file(path, world_from_file, context + ".file");
    identity += sha256_file(path);
    for (LoadedMesh& part : loaded) {
      TriangleMesh m = std::move(part.mesh);
      m.name = loaded.size() == 1 ? entry.name : entry.name + "/" + std::to_string(meshes.size());
      m.obstacle = entry.obstacle;
      if (!entry.texture.empty()) {
        m.texture = add_texture((fs::path(folder) / entry.texture).lexically_normal().string(), context + ".texture");
        m.color = {1, 1, 1};
      } else if (!part.embedded_texture.empty()) {
        textures.push_back(decode_embedded(part.embedded_texture, part.texture_path));
        m.texture = static_cast<int>(textures.size() - 1);
      } else if (!part.texture_path.empty()) {
        m.texture = add_texture(part.texture_path, context + " material texture");
      }
      if (m.texture >= 0 && m.uvs.empty()) {
        throw InputError(context + ": " + path + ": textured mesh has no texture coordinates");
      }
      meshes.push_back(std::move(m));
    }
  }
  spec.name = display_name.empty() ? spec.name : display_name;
  return World::from_parts(std::move(spec), std::move(meshes), std::move(textures), sha256_hex(identity));
}

}  // namespace

std::string shipped_world_folder(const std::string& name) {
  fs::path folder = fs::path(assets_dir()) / "worlds" / name;
  return fs::exists(folder / "world.yaml") ? folder.string() : "";
}

std::shared_ptr<const World> World::load(const std::string& name, const RewardEdit& reward_edit) {
  if (name.rfind("procedural:", 0) == 0) {
    const std::string seed_text = name.substr(11);
    char* end = nullptr;
    unsigned long long seed = std::strtoull(seed_text.c_str(), &end, 10);
    if (seed_text.empty() || *end != '\0') {
      throw InputError("world '" + name + "': expected procedural:<seed> with a non-negative integer seed");
    }
    return build_procedural_world(seed, reward_edit);
  }
  if (fs::is_regular_file(name)) return load_world_file(name, "", reward_edit);
  if (fs::is_directory(name) && fs::exists(fs::path(name) / "world.yaml")) {
    return load_world_file((fs::path(name) / "world.yaml").string(), "", reward_edit);
  }
  const std::string folder = shipped_world_folder(name);
  if (folder.empty()) {
    std::string known;
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(fs::path(assets_dir()) / "worlds", ec)) {
      if (fs::exists(entry.path() / "world.yaml")) known += (known.empty() ? "" : ", ") + entry.path().filename().string();
    }
    throw InputError("unknown world '" + name + "' (shipped: " + known +
                     "; or a path to a world.yaml, or procedural:<seed>)");
  }
  return load_world_file((fs::path(folder) / "world.yaml").string(), name, reward_edit);
}

std::shared_ptr<const World> World::from_parts(WorldSpec spec, std::vector<TriangleMesh> meshes,
                                               std::vector<Texture> textures, std::string sha256) {
  std::shared_ptr<World> w(new World());
  w->name_ = spec.name;
  w->sha256_ = std::move(sha256);
  w->camera_ = PinholeCamera::from_spec(spec.camera);
  w->spec_ = std::move(spec);
  w->meshes_ = std::move(meshes);
  w->textures_ = std::move(textures);
  for (const TriangleMesh& m : w->meshes_) {
    if (m.texture >= static_cast<int>(w->textures_.size())) throw RunError("mesh " + m.name + ": bad texture index");
  }
  w->obstacles_ = std::make_unique<ObstacleField>(w->meshes_);
  w->renderer_ = std::make_unique<Renderer>(w->meshes_, w->textures_, w->spec_.render);
  return w;
}

bool World::inside_obstacle(const Eigen::Vector3d& point) const {
  // Parity along a horizontal ray (obstacles are closed prisms; a slanted direction avoids edges).
  return renderer_->count_obstacle_crossings(point, Eigen::Vector3d(0.8191, 0.5736, 0.0123)) % 2 == 1;
}

void World::render(const VehicleState& state, uint8_t* rgb, float* depth) const {
  renderer_->render(camera_, world_from_camera(state), rgb, depth);
}

}  // namespace dcuprl

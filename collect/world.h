// The immutable world (the MuJoCo `mjModel` of this project): meshes, textures, the FCL obstacle field,
// the Embree scene and the camera, built once and shared read-only by every environment instance.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "collect/camera.h"
#include "collect/collision.h"
#include "collect/mesh.h"
#include "collect/renderer.h"
#include "collect/texture.h"
#include "collect/vehicle.h"
#include "collect/world_spec.h"

namespace dcuprl {

class World {
 public:
  // `name`: a shipped world ("stage1"), a path to a world.yaml or its folder, or "procedural:<seed>".
  // InputError names the world, file and field for anything missing or malformed.
  static std::shared_ptr<const World> load(const std::string& name, const RewardEdit& reward_edit = {});
  static std::shared_ptr<const World> from_parts(WorldSpec spec, std::vector<TriangleMesh> meshes,
                                                 std::vector<Texture> textures, std::string sha256);

  const std::string& name() const { return name_; }
  const std::string& sha256() const { return sha256_; }
  const WorldSpec& spec() const { return spec_; }
  const PinholeCamera& camera() const { return camera_; }
  const std::vector<TriangleMesh>& meshes() const { return meshes_; }
  const ObstacleField& obstacles() const { return *obstacles_; }
  const Renderer& renderer() const { return *renderer_; }

  ClearanceQuery clearance(const Eigen::Vector3d& point) const { return obstacles_->clearance(point); }
  // Inside a closed obstacle mesh (where the clearance to its surface is no safety at all).
  bool inside_obstacle(const Eigen::Vector3d& point) const;
  void render(const VehicleState& state, uint8_t* rgb, float* depth) const;

 private:
  World() = default;
  std::string name_, sha256_;
  WorldSpec spec_;
  PinholeCamera camera_;
  std::vector<TriangleMesh> meshes_;
  std::vector<Texture> textures_;
  std::unique_ptr<ObstacleField> obstacles_;
  std::unique_ptr<Renderer> renderer_;
};

// The folder of a shipped world under assets/worlds, or "" when there is none.
std::string shipped_world_folder(const std::string& name);

}  // namespace dcuprl

// Embree ray casting of a world into RGB uint8 and z-depth float32 (metres), one 8-ray packet per 8
// pixels of a row. Lambert + ambient shading of trilinearly filtered textures; rays that hit nothing get
// depth far_m and a sky gradient. Const and deterministic: the same state gives the same bytes, from any
// thread.
#pragma once
#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Geometry>

#include "collect/camera.h"
#include "collect/mesh.h"
#include "collect/texture.h"
#include "collect/world_spec.h"

namespace dcuprl {

struct RayHit {
  double t = 0;   // along the (unnormalised) direction
  int mesh = -1;  // -1: miss
};

class Renderer {
 public:
  // Copies what it needs of the meshes but keeps a pointer to `textures`: they must outlive the renderer
  // (the World owns both).
  Renderer(const std::vector<TriangleMesh>& meshes, const std::vector<Texture>& textures, const RenderSpec& spec);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // rgb: H*W*3 bytes, depth: H*W floats, both row-major.
  void render(const PinholeCamera& camera, const Eigen::Isometry3d& world_from_camera, uint8_t* rgb,
              float* depth) const;

  RayHit cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double t_max) const;
  // Counts surface crossings of obstacle meshes along a ray: odd means the origin is inside one.
  int count_obstacle_crossings(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace dcuprl

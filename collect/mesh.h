// A triangle mesh placed in world coordinates, with per-vertex UVs (origin bottom-left, as assimp reports
// them) and the index of its texture in the world's texture list.
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace dcuprl {

struct TriangleMesh {
  std::string name;
  std::vector<Eigen::Vector3f> positions;
  std::vector<Eigen::Vector2f> uvs;  // one per position; empty: no texture coordinates
  std::vector<std::array<uint32_t, 3>> triangles;
  int texture = -1;                   // index into World textures, -1: flat colour
  Eigen::Vector3f color{0.8f, 0.8f, 0.8f};  // multiplies the texture; linear 0..1
  bool obstacle = false;
};

}  // namespace dcuprl

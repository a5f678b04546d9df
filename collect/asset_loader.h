// Loads mesh files through assimp (OBJ, glTF and whatever else assimp reads) into world-space triangle
// meshes, with UVs and each material's diffuse colour and texture.
#pragma once
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "collect/mesh.h"

namespace dcuprl {

struct LoadedMesh {
  TriangleMesh mesh;            // texture index not yet assigned
  std::string texture_path;     // material's diffuse texture resolved against the mesh file; may be empty
  std::vector<uint8_t> embedded_texture;  // encoded image bytes when the file embeds its texture
};

// Throws InputError "<context>: <path>: ..." when the file is missing or unreadable or has no triangles.
std::vector<LoadedMesh> load_mesh_file(const std::string& path, const Eigen::Affine3d& world_from_file,
                                       const std::string& context);

}  // namespace dcuprl

// Writes a triangle mesh as Wavefront OBJ with an MTL material naming its diffuse texture, the format the
// shipped worlds use and assimp reads back.
#pragma once
#include <string>

#include "collect/mesh.h"

namespace dcuprl {

// Writes <path> and <path without .obj>.mtl; `texture_file` is relative to the OBJ's folder (may be empty).
void write_obj(const std::string& path, const TriangleMesh& mesh, const std::string& texture_file);

}  // namespace dcuprl

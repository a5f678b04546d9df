// The smallest distance between two meshes (0 when they touch or overlap), by FCL: world_check's
// narrowest passage and the worlds' passage tests. Builds both hierarchies on each call.
#pragma once
#include "collect/mesh.h"

namespace dcuprl {

double mesh_distance(const TriangleMesh& a, const TriangleMesh& b);

}  // namespace dcuprl

// One FCL bounding-volume hierarchy over triangle meshes (OBBRSS: exact distances), shared by the obstacle
// field and the mesh-to-mesh distance. FCL's types stay inside collect/.
#pragma once
#include <memory>
#include <vector>

#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/math/bv/OBBRSS.h>

#include "collect/mesh.h"

namespace dcuprl {

using FclMeshModel = fcl::BVHModel<fcl::OBBRSSd>;

// The meshes' triangles in one model. triangle_mesh, when not null, receives mesh_ids[k] for each triangle
// of meshes[k], in the model's triangle order.
std::shared_ptr<FclMeshModel> build_fcl_model(const std::vector<const TriangleMesh*>& meshes,
                                              std::vector<int>* triangle_mesh = nullptr,
                                              const std::vector<int>& mesh_ids = {});

}  // namespace dcuprl

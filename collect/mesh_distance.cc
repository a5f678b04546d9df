#include "collect/mesh_distance.h"

#include <algorithm>

#include <fcl/narrowphase/collision_object.h>
#include <fcl/narrowphase/distance.h>

#include "collect/fcl_bvh.h"

namespace dcuprl {

struct MeshDistances::Impl {
  std::vector<std::shared_ptr<FclMeshModel>> models;
};

MeshDistances::MeshDistances(const std::vector<TriangleMesh>& meshes) : impl_(std::make_unique<Impl>()) {
  for (const TriangleMesh& m : meshes) impl_->models.push_back(build_fcl_model({&m}));
}

MeshDistances::~MeshDistances() = default;

double MeshDistances::between(size_t mesh_a, size_t mesh_b) const {
  fcl::CollisionObjectd a(impl_->models.at(mesh_a)), b(impl_->models.at(mesh_b));
  fcl::DistanceRequestd request;
  fcl::DistanceResultd result;
  fcl::distance(&a, &b, request, result);
  return std::max(0.0, result.min_distance);
}

}  // namespace dcuprl

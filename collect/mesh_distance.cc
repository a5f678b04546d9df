#include "collect/mesh_distance.h"

#include <algorithm>

#include <fcl/narrowphase/collision_object.h>
#include <fcl/narrowphase/distance.h>

#include "collect/fcl_bvh.h"

namespace dcuprl {

double mesh_distance(const TriangleMesh& a, const TriangleMesh& b) {
  fcl::CollisionObjectd object_a(build_fcl_model({&a})), object_b(build_fcl_model({&b}));
  fcl::DistanceRequestd request;
  fcl::DistanceResultd result;
  fcl::distance(&object_a, &object_b, request, result);
  return std::max(0.0, result.min_distance);
}

}  // namespace dcuprl

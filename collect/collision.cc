#include "collect/collision.h"

#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision_object.h>
#include <fcl/narrowphase/distance.h>

#include <limits>

#include "collect/fcl_bvh.h"

namespace dcuprl {
namespace {

// FCL has no point primitive; a tiny sphere's distance plus its radius is the exact point distance.
constexpr double kProbeRadius = 1e-4;

}  // namespace

struct ObstacleField::Impl {
  std::shared_ptr<FclMeshModel> model;
  std::unique_ptr<fcl::CollisionObjectd> object;
  std::shared_ptr<fcl::Sphered> probe = std::make_shared<fcl::Sphered>(kProbeRadius);
};

ObstacleField::ObstacleField(const std::vector<TriangleMesh>& meshes) : impl_(std::make_unique<Impl>()) {
  std::vector<const TriangleMesh*> obstacles;
  std::vector<int> ids;
  for (size_t i = 0; i < meshes.size(); ++i) {
    if (meshes[i].obstacle && !meshes[i].triangles.empty()) {
      obstacles.push_back(&meshes[i]);
      ids.push_back(static_cast<int>(i));
    }
  }
  if (obstacles.empty()) return;
  impl_->model = build_fcl_model(obstacles, &triangle_mesh_, ids);
  impl_->object = std::make_unique<fcl::CollisionObjectd>(impl_->model);
}

ObstacleField::~ObstacleField() = default;

ClearanceQuery ObstacleField::clearance(const Eigen::Vector3d& point) const {
  ClearanceQuery q;
  if (empty()) {
    q.clearance_m = std::numeric_limits<double>::infinity();
    return q;
  }
  fcl::CollisionObjectd probe(impl_->probe, fcl::Transform3d(Eigen::Translation3d(point)));
  fcl::DistanceRequestd request(true);  // nearest points
  fcl::DistanceResultd result;
  fcl::distance(impl_->object.get(), &probe, request, result);
  if (result.min_distance <= 0) {  // touching or overlapping: FCL reports -1, not a distance
    q.clearance_m = 0;
  } else {
    q.clearance_m = result.min_distance + kProbeRadius;
  }
  if (result.b1 >= 0 && static_cast<size_t>(result.b1) < triangle_mesh_.size()) q.mesh = triangle_mesh_[result.b1];
  q.nearest = result.nearest_points[0];
  return q;
}

}  // namespace dcuprl

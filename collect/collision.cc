#include "collect/collision.h"

#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/math/bv/OBBRSS.h>
#include <fcl/narrowphase/collision_object.h>
#include <fcl/narrowphase/distance.h>

#include <limits>
#include <map>

namespace dcuprl {
namespace {

using Model = fcl::BVHModel<fcl::OBBRSSd>;

// FCL has no point primitive; a tiny sphere's distance plus its radius is the exact point distance.
constexpr double kProbeRadius = 1e-4;

std::shared_ptr<Model> build_model(const std::vector<const TriangleMesh*>& meshes, std::vector<int>* tri_mesh,
                                   const std::vector<int>& mesh_ids) {
  std::vector<fcl::Vector3d> vertices;
  std::vector<fcl::Triangle> triangles;
  for (size_t k = 0; k < meshes.size(); ++k) {
    const TriangleMesh& m = *meshes[k];
    const size_t base = vertices.size();
    for (const auto& p : m.positions) vertices.emplace_back(p.cast<double>());
    for (const auto& t : m.triangles) {
      triangles.emplace_back(base + t[0], base + t[1], base + t[2]);
      if (tri_mesh) tri_mesh->push_back(mesh_ids[k]);
    }
  }
  auto model = std::make_shared<Model>();
  model->beginModel(static_cast<int>(triangles.size()), static_cast<int>(vertices.size()));
  model->addSubModel(vertices, triangles);
  model->endModel();
  return model;
}

}  // namespace

struct ObstacleField::Impl {
  std::shared_ptr<Model> model;
  std::unique_ptr<fcl::CollisionObjectd> object;
  std::shared_ptr<fcl::Sphered> probe = std::make_shared<fcl::Sphered>(kProbeRadius);
  std::map<int, std::shared_ptr<Model>> per_mesh;  // for mesh_distance
  std::vector<const TriangleMesh*> meshes;
};

ObstacleField::ObstacleField(const std::vector<TriangleMesh>& meshes) : impl_(std::make_unique<Impl>()) {
  std::vector<const TriangleMesh*> obstacles;
  std::vector<int> ids;
  for (size_t i = 0; i < meshes.size(); ++i) {
    impl_->meshes.push_back(&meshes[i]);
    if (meshes[i].obstacle && !meshes[i].triangles.empty()) {
      obstacles.push_back(&meshes[i]);
      ids.push_back(static_cast<int>(i));
    }
  }
  if (obstacles.empty()) return;
  impl_->model = build_model(obstacles, &triangle_mesh_, ids);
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

double ObstacleField::mesh_distance(int mesh_a, int mesh_b) const {
  auto model_of = [&](int id) {
    auto it = impl_->per_mesh.find(id);
    if (it != impl_->per_mesh.end()) return it->second;
    auto model = build_model({impl_->meshes.at(static_cast<size_t>(id))}, nullptr, {id});
    impl_->per_mesh[id] = model;
    return model;
  };
  fcl::CollisionObjectd a(model_of(mesh_a)), b(model_of(mesh_b));
  fcl::DistanceRequestd request;
  fcl::DistanceResultd result;
  fcl::distance(&a, &b, request, result);
  return std::max(0.0, result.min_distance);
}

}  // namespace dcuprl

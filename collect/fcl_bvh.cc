#include "collect/fcl_bvh.h"

namespace dcuprl {

std::shared_ptr<FclMeshModel> build_fcl_model(const std::vector<const TriangleMesh*>& meshes, std::vector<int>* triangle_mesh,
                                              const std::vector<int>& mesh_ids) {
  std::vector<fcl::Vector3d> vertices;
  std::vector<fcl::Triangle> triangles;
  for (size_t k = 0; k < meshes.size(); ++k) {
    const TriangleMesh& m = *meshes[k];
    const size_t base = vertices.size();
    for (const auto& p : m.positions) vertices.emplace_back(p.cast<double>());
    for (const auto& t : m.triangles) {
      triangles.emplace_back(base + t[0], base + t[1], base + t[2]);
      if (triangle_mesh) triangle_mesh->push_back(mesh_ids.at(k));
    }
  }
  auto model = std::make_shared<FclMeshModel>();
  model->beginModel(static_cast<int>(triangles.size()), static_cast<int>(vertices.size()));
  model->addSubModel(vertices, triangles);
  model->endModel();
  return model;
}

}  // namespace dcuprl

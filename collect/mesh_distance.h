// The smallest distance between two meshes of a world (0 when they touch or overlap), by FCL: world_check's
// narrowest passage and the worlds' passage tests. Each mesh's hierarchy is built once, at construction, so
// the all-pairs loops of its users build n of them, not n^2; const and safe from many threads afterwards.
#pragma once
#include <memory>
#include <vector>

#include "collect/mesh.h"

namespace dcuprl {

class MeshDistances {
 public:
  explicit MeshDistances(const std::vector<TriangleMesh>& meshes);
  ~MeshDistances();
  MeshDistances(const MeshDistances&) = delete;
  MeshDistances& operator=(const MeshDistances&) = delete;

  double between(size_t mesh_a, size_t mesh_b) const;  // indices into the meshes given

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace dcuprl

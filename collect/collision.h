// Clearance of the vehicle: the 3-D distance from a point (the body origin) to the nearest obstacle
// triangle, by FCL over one BVH of every mesh marked `obstacle`. Const and safe to call from many threads.
#pragma once
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "collect/mesh.h"

namespace dcuprl {

struct ClearanceQuery {
  double clearance_m = 0;          // within 1e-4 m of 0 when the point touches a surface
  int mesh = -1;                   // index into the world's meshes of the nearest obstacle
  Eigen::Vector3d nearest{0, 0, 0};  // nearest point on that obstacle
};

class ObstacleField {
 public:
  // meshes: all world meshes; only those with obstacle = true are used.
  explicit ObstacleField(const std::vector<TriangleMesh>& meshes);
  ~ObstacleField();
  ObstacleField(const ObstacleField&) = delete;
  ObstacleField& operator=(const ObstacleField&) = delete;

  bool empty() const { return triangle_mesh_.empty(); }
  ClearanceQuery clearance(const Eigen::Vector3d& point) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::vector<int> triangle_mesh_;  // BVH triangle -> world mesh index
};

}  // namespace dcuprl

#include "evaluate/world_outline.h"

#include "collect/world.h"

namespace dcuprl {

std::vector<std::array<double, 4>> obstacle_outline(const World& world, double z) {
  std::vector<std::array<double, 4>> segments;
  for (const TriangleMesh& mesh : world.meshes()) {
    if (!mesh.obstacle) continue;
    for (const auto& tri : mesh.triangles) {
      std::array<double, 2> cut[3];
      int n = 0;
      for (int e = 0; e < 3 && n < 3; ++e) {
        const Eigen::Vector3f& a = mesh.positions[tri[static_cast<size_t>(e)]];
        const Eigen::Vector3f& b = mesh.positions[tri[static_cast<size_t>((e + 1) % 3)]];
        const double da = a.z() - z, db = b.z() - z;
        if ((da < 0) == (db < 0)) continue;  // the edge does not cross the plane
        const double t = da / (da - db);
        cut[n++] = {a.x() + t * (b.x() - a.x()), a.y() + t * (b.y() - a.y())};
      }
      if (n >= 2) segments.push_back({cut[0][0], cut[0][1], cut[1][0], cut[1][1]});
    }
  }
  return segments;
}

}  // namespace dcuprl

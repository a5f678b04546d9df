#include "collect/mesh_primitives.h"

#include <cmath>

namespace dcuprl {
namespace {

void add_quad(TriangleMesh& m, const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& c,
              const Eigen::Vector3f& d, const Eigen::Vector2f& ua, const Eigen::Vector2f& ub,
              const Eigen::Vector2f& uc, const Eigen::Vector2f& ud) {
  // a b c d counter-clockwise seen from outside.
  uint32_t base = static_cast<uint32_t>(m.positions.size());
  m.positions.insert(m.positions.end(), {a, b, c, d});
  m.uvs.insert(m.uvs.end(), {ua, ub, uc, ud});
  m.triangles.push_back({base, base + 1, base + 2});
  m.triangles.push_back({base, base + 2, base + 3});
}

void add_cap(TriangleMesh& m, const std::vector<Eigen::Vector2f>& poly, float z, bool up, float tile_m) {
  // Fan triangulation: fine for the convex polygons we build.
  uint32_t base = static_cast<uint32_t>(m.positions.size());
  for (const auto& p : poly) {
    m.positions.emplace_back(p.x(), p.y(), z);
    m.uvs.emplace_back(p.x() / tile_m, p.y() / tile_m);
  }
  for (uint32_t i = 1; i + 1 < poly.size(); ++i) {
    if (up) {
      m.triangles.push_back({base, base + i, base + i + 1});
    } else {
      m.triangles.push_back({base, base + i + 1, base + i});
    }
  }
}

}  // namespace

std::vector<Eigen::Vector2f> regular_polygon(const Eigen::Vector2f& centre, float radius, int sides, float phase_rad) {
  std::vector<Eigen::Vector2f> poly;
  for (int i = 0; i < sides; ++i) {
    double a = phase_rad + 2.0 * M_PI * i / sides;
    poly.emplace_back(centre.x() + radius * static_cast<float>(std::cos(a)),
                      centre.y() + radius * static_cast<float>(std::sin(a)));
  }
  return poly;
}

TriangleMesh make_prism(const std::vector<Eigen::Vector2f>& polygon, float z0, float z1, float tile_m) {
  TriangleMesh m;
  float s = 0;  // distance along the perimeter gives continuous u around the prism
  for (size_t i = 0; i < polygon.size(); ++i) {
    const Eigen::Vector2f& p = polygon[i];
    const Eigen::Vector2f& q = polygon[(i + 1) % polygon.size()];
    float len = (q - p).norm();
    add_quad(m, {p.x(), p.y(), z0}, {q.x(), q.y(), z0}, {q.x(), q.y(), z1}, {p.x(), p.y(), z1},
             {s / tile_m, z0 / tile_m}, {(s + len) / tile_m, z0 / tile_m}, {(s + len) / tile_m, z1 / tile_m},
             {s / tile_m, z1 / tile_m});
    s += len;
  }
  add_cap(m, polygon, z1, true, tile_m);
  add_cap(m, polygon, z0, false, tile_m);
  return m;
}

TriangleMesh make_box(const Eigen::Vector3f& centre, const Eigen::Vector3f& size, float yaw_rad, float tile_m) {
  const float hx = size.x() / 2, hy = size.y() / 2;
  const float c = std::cos(yaw_rad), s = std::sin(yaw_rad);
  std::vector<Eigen::Vector2f> poly;
  for (auto [x, y] : {std::pair{-hx, -hy}, {hx, -hy}, {hx, hy}, {-hx, hy}}) {
    poly.emplace_back(centre.x() + c * x - s * y, centre.y() + s * x + c * y);
  }
  return make_prism(poly, centre.z() - size.z() / 2, centre.z() + size.z() / 2, tile_m);
}

TriangleMesh make_cylinder(const Eigen::Vector2f& centre, float radius, float z0, float z1, int segments,
                           float tile_m) {
  return make_prism(regular_polygon(centre, radius, segments, 0.0f), z0, z1, tile_m);
}

TriangleMesh make_plane(float cx, float cy, float size_x, float size_y, float z, bool facing_up, float tile_m) {
  std::vector<Eigen::Vector2f> poly = {{cx - size_x / 2, cy - size_y / 2},
                                       {cx + size_x / 2, cy - size_y / 2},
                                       {cx + size_x / 2, cy + size_y / 2},
                                       {cx - size_x / 2, cy + size_y / 2}};
  TriangleMesh m;
  add_cap(m, poly, z, facing_up, tile_m);
  return m;
}

}  // namespace dcuprl

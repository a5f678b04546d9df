// Closed, outward-facing meshes of the shapes the shipped and procedural worlds are made of. UVs are in
// metres divided by `tile_m`, so a texture covers tile_m x tile_m of surface whatever the shape's size.
#pragma once
#include <vector>

#include <Eigen/Core>

#include "collect/mesh.h"

namespace dcuprl {

// Axis-aligned box centred at `centre`, rotated by yaw about +z.
TriangleMesh make_box(const Eigen::Vector3f& centre, const Eigen::Vector3f& size, float yaw_rad, float tile_m);
// Vertical prism over a counter-clockwise polygon (x, y), from z0 to z1, with caps.
TriangleMesh make_prism(const std::vector<Eigen::Vector2f>& polygon, float z0, float z1, float tile_m);
// Vertical cylinder approximated by `segments` flat sides (vertices on the true circle).
TriangleMesh make_cylinder(const Eigen::Vector2f& centre, float radius, float z0, float z1, int segments, float tile_m);
// Regular polygon of `sides` vertices, the first at angle `phase_rad`.
std::vector<Eigen::Vector2f> regular_polygon(const Eigen::Vector2f& centre, float radius, int sides, float phase_rad);
// Horizontal rectangle at height z, facing up (or down), centred at (cx, cy).
TriangleMesh make_plane(float cx, float cy, float size_x, float size_y, float z, bool facing_up, float tile_m);

}  // namespace dcuprl

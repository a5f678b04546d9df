// Kinematic UAV at fixed altitude: state (x, y, z, yaw), body-frame velocity held constant over a control
// period and integrated exactly (a circular arc when turning).
#pragma once
#include <array>

#include <Eigen/Geometry>

#include "collect/world_spec.h"

namespace dcuprl {

struct VehicleState {
  double x = 0, y = 0, z = 0, yaw = 0;  // yaw about +z, 0 = facing +x
};

struct BodyVelocity {
  double forward_m_s = 0, lateral_m_s = 0, yaw_rate_rad_s = 0;  // lateral: +y (left)
};

// The paper's action mapping: a in [-1, 1]^2, v = max_v (a0 + 1) / 2, omega = max_omega a1.
BodyVelocity velocity_from_action(double a0, double a1, const VehicleSpec& spec);

// Exact integration of constant body velocity over t seconds.
VehicleState integrate(const VehicleState& s, const BodyVelocity& v, double t_s);

// Speed along the path (arc length per second).
inline double path_speed(const BodyVelocity& v) { return std::hypot(v.forward_m_s, v.lateral_m_s); }

Eigen::Isometry3d world_from_body(const VehicleState& s);
Eigen::Isometry3d world_from_camera(const VehicleState& s);
// x y z qw qx qy qz (Hamilton, world from body).
std::array<double, 7> pose7(const VehicleState& s);
double wrap_angle(double a);

}  // namespace dcuprl

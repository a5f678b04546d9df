#include "collect/vehicle.h"

#include <algorithm>
#include <cmath>

#include "collect/camera.h"

namespace dcuprl {

BodyVelocity velocity_from_action(double a0, double a1, const VehicleSpec& spec) {
  a0 = std::clamp(a0, -1.0, 1.0);
  a1 = std::clamp(a1, -1.0, 1.0);
  return {spec.max_linear_m_s * (a0 + 1.0) / 2.0, 0.0, spec.max_yaw_rate_rad_s * a1};
}

double wrap_angle(double a) {
  a = std::fmod(a + M_PI, 2.0 * M_PI);
  if (a < 0) a += 2.0 * M_PI;
  return a - M_PI;
}

VehicleState integrate(const VehicleState& s, const BodyVelocity& v, double t) {
  const double w = v.yaw_rate_rad_s, dtheta = w * t;
  // Displacement in the start's body frame: integral of R(w tau) [vx, vy] over [0, t].
  double sin_term, cos_term;  // sin(wt)/w and (1 - cos(wt))/w, with their series near w = 0
  if (std::abs(dtheta) < 1e-6) {
    sin_term = t * (1.0 - dtheta * dtheta / 6.0);
    cos_term = t * (dtheta / 2.0);
  } else {
    sin_term = std::sin(dtheta) / w;
    cos_term = (1.0 - std::cos(dtheta)) / w;
  }
  const double bx = v.forward_m_s * sin_term - v.lateral_m_s * cos_term;
  const double by = v.forward_m_s * cos_term + v.lateral_m_s * sin_term;
  const double c = std::cos(s.yaw), sn = std::sin(s.yaw);
  return {s.x + c * bx - sn * by, s.y + sn * bx + c * by, s.z, wrap_angle(s.yaw + dtheta)};
}

Eigen::Isometry3d world_from_body(const VehicleState& s) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(s.x, s.y, s.z);
  T.linear() = Eigen::AngleAxisd(s.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return T;
}

Eigen::Isometry3d world_from_camera(const VehicleState& s) {
  Eigen::Isometry3d T = world_from_body(s);
  T.linear() = T.linear() * body_from_camera_rotation();
  return T;
}

std::array<double, 7> pose7(const VehicleState& s) {
  return {s.x, s.y, s.z, std::cos(s.yaw / 2), 0.0, 0.0, std::sin(s.yaw / 2)};
}

}  // namespace dcuprl

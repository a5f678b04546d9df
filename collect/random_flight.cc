#include "collect/random_flight.h"

#include <algorithm>
#include <cmath>

#include "core/config.h"

namespace dcuprl {

// Each in a stated range (an error names the file, the key and the value).
RandomFlightSpec read_random_flight_spec(const Config& c) {
  RandomFlightSpec s;
  s.speed_scale = c.get_in_range<double>("collect.speed_scale", s.speed_scale, 0, 100, true);
  s.yaw_scale = c.get_in_range<double>("collect.yaw_scale", s.yaw_scale, 0, 100);
  s.lateral_m_s = c.get_in_range<double>("collect.lateral_m_s", s.lateral_m_s, 0, 100);
  s.forward_mean = c.get_in_range<double>("collect.forward_mean", s.forward_mean, -1, 1);
  s.ou_theta = c.get_in_range<double>("collect.ou_theta", s.ou_theta, 0, 100);
  s.ou_sigma = c.get_in_range<double>("collect.ou_sigma", s.ou_sigma, 0, 100);
  s.avoid_clearance_m = c.get_in_range<double>("collect.avoid_clearance_m", s.avoid_clearance_m, 0, 100);
  s.avoid_escape_m_s = c.get_in_range<double>("collect.avoid_escape_m_s", s.avoid_escape_m_s, 0, 100);
  s.avoid_slide_m_s = c.get_in_range<double>("collect.avoid_slide_m_s", s.avoid_slide_m_s, 0, 100);
  return s;
}

RandomFlight::RandomFlight(const RandomFlightSpec& spec, uint64_t seed) : spec_(spec), rng_(seed) {
  forward_ = std::clamp(spec.forward_mean + 0.3 * rng_.normal(), -1.0, 1.0);
  yaw_ = std::clamp(0.5 * rng_.normal(), -1.0, 1.0);
  lateral_ = std::clamp(0.5 * rng_.normal(), -1.0, 1.0);
}

BodyVelocity RandomFlight::next(const World& world, const EnvState& state) {
  const VehicleSpec& v = world.spec().vehicle;
  const double dt = v.dt_s, noise = spec_.ou_sigma * std::sqrt(dt);
  auto ou = [&](double x, double mean) {
    return std::clamp(x + spec_.ou_theta * (mean - x) * dt + noise * rng_.normal(), -1.0, 1.0);
  };
  forward_ = ou(forward_, spec_.forward_mean);
  yaw_ = ou(yaw_, 0.0);
  lateral_ = ou(lateral_, 0.0);
  BodyVelocity out{spec_.speed_scale * v.max_linear_m_s * (forward_ + 1) / 2, spec_.lateral_m_s * lateral_,
                   spec_.yaw_scale * v.max_yaw_rate_rad_s * yaw_};
  const double crash = world.spec().reward.crash_clearance_m;
  if (spec_.avoid_clearance_m > crash && state.clearance_m < spec_.avoid_clearance_m) {
    // Brake, push away and slide along: the velocity toward the obstacles is replaced by one away from them,
    // the motion along them kept at least avoid_slide_m_s, and the heading turns away no faster than the
    // flight's own yaw limit (a spin would leave nothing to learn from). The direction to the obstacles is
    // the clearance's slope over +-25 cm: in a corner or a passage it points between both sides, where the
    // nearest point alone flips from one to the other every step.
    const double x = state.vehicle.x, y = state.vehicle.y, z = state.vehicle.z, h = 0.25;
    const double gx = world.clearance({x + h, y, z}).clearance_m - world.clearance({x - h, y, z}).clearance_m;
    const double gy = world.clearance({x, y + h, z}).clearance_m - world.clearance({x, y - h, z}).clearance_m;
    const double c = std::cos(state.vehicle.yaw), s = std::sin(state.vehicle.yaw);
    const double ahead = -(c * gx + s * gy), left = -(-s * gx + c * gy), norm = std::hypot(ahead, left);
    if (norm > 0) {
      const double nx = ahead / norm, ny = left / norm;  // unit vector to the obstacle, body frame
      const double urgency = std::clamp((spec_.avoid_clearance_m - state.clearance_m) / (spec_.avoid_clearance_m - crash),
                                        0.0, 1.0);
      // Slide (sideways motion: the most parallax) in the direction already under way along the tangent.
      const double tx = -ny, ty = nx;
      const double along = out.forward_m_s * tx + out.lateral_m_s * ty;
      const double side = along != 0 ? (along > 0 ? 1.0 : -1.0) : (yaw_ >= 0 ? 1.0 : -1.0);
      const double toward = std::max(0.0, out.forward_m_s * nx + out.lateral_m_s * ny);
      const double escape = urgency * spec_.avoid_escape_m_s;
      const double slide = std::max(0.0, spec_.avoid_slide_m_s - std::abs(along));
      out.forward_m_s += -(toward + escape) * nx + side * slide * tx;
      out.lateral_m_s += -(toward + escape) * ny + side * slide * ty;
      out.yaw_rate_rad_s = spec_.yaw_scale * v.max_yaw_rate_rad_s * (ny > 0 ? -1.0 : 1.0);
    }
  }
  return out;
}

}  // namespace dcuprl

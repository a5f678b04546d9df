#include "collect/random_flight.h"

#include <algorithm>
#include <cmath>

#include "core/config.h"

namespace dcuprl {

RandomFlightSpec read_random_flight_spec(const Config& c) {
  RandomFlightSpec s;
  s.speed_scale = c.get<double>("collect.speed_scale", s.speed_scale);
  s.yaw_scale = c.get<double>("collect.yaw_scale", s.yaw_scale);
  s.lateral_m_s = c.get<double>("collect.lateral_m_s", s.lateral_m_s);
  s.forward_mean = c.get<double>("collect.forward_mean", s.forward_mean);
  s.ou_theta = c.get<double>("collect.ou_theta", s.ou_theta);
  s.ou_sigma = c.get<double>("collect.ou_sigma", s.ou_sigma);
  s.avoid_clearance_m = c.get<double>("collect.avoid_clearance_m", s.avoid_clearance_m);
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
  double forward = forward_, yaw = yaw_, lateral = lateral_;
  const double crash = world.spec().reward.crash_clearance_m;
  if (spec_.avoid_clearance_m > crash && state.clearance_m < spec_.avoid_clearance_m) {
    const ClearanceQuery q = world.clearance({state.vehicle.x, state.vehicle.y, state.vehicle.z});
    const double dx = q.nearest.x() - state.vehicle.x, dy = q.nearest.y() - state.vehicle.y;
    const double c = std::cos(state.vehicle.yaw), s = std::sin(state.vehicle.yaw);
    const double ahead = c * dx + s * dy, left = -s * dx + c * dy;
    const double urgency = std::clamp((spec_.avoid_clearance_m - state.clearance_m) / (spec_.avoid_clearance_m - crash),
                                      0.0, 1.0);
    if (ahead > 0) forward = forward * (1 - urgency) - urgency;  // brake to a stop
    yaw = left > 0 ? -1.0 : 1.0;                                 // turn away
    lateral = std::clamp(lateral - urgency * (left > 0 ? 1.0 : -1.0), -1.0, 1.0);
  }
  return {spec_.speed_scale * v.max_linear_m_s * (forward + 1) / 2, spec_.lateral_m_s * lateral,
          spec_.yaw_scale * v.max_yaw_rate_rad_s * yaw};
}

}  // namespace dcuprl

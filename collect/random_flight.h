// collect's random flight: temporally correlated random velocities (an Ornstein-Uhlenbeck process on
// forward speed, yaw rate and sideways speed, in normalised units), so consecutive frames have parallax,
// faster and sideways beyond the agent's limits (DESIGN.md: the agent's 4.4 cm a step gives ~1 px of
// parallax), turning gently: self-supervised depth needs the image motion of a rotation to stay at or
// below the parallax of the translation (core/motion.h). An optional reflex brakes and strafes away from the
// nearest obstacle, turning no faster than the flight does, which makes sequences longer without spins; it
// uses the simulator's clearance, which is fine for data collection and never reaches the agent.
#pragma once
#include <cstdint>

#include "collect/env.h"
#include "core/rng.h"

namespace dcuprl {

class Config;

struct RandomFlightSpec {
  double speed_scale = 3.0;        // forward speed up to speed_scale x max_linear_m_s
  double yaw_scale = 0.4;          // yaw rate up to yaw_scale x max_yaw_rate_rad_s
  double lateral_m_s = 0.3;        // sideways speed up to this
  double forward_mean = 0.3;       // OU mean of the normalised forward command
  double ou_theta = 0.5;           // 1/s, mean reversion
  double ou_sigma = 0.6;           // per sqrt(s)
  double avoid_clearance_m = 1.0;  // reflex below this clearance; 0 turns it off
  double avoid_escape_m_s = 0.3;   // reflex speed away from the obstacle at the crash clearance
  double avoid_slide_m_s = 0.3;    // reflex speed along the obstacle, at least
};

RandomFlightSpec read_random_flight_spec(const Config& config);  // keys collect.*

class RandomFlight {
 public:
  RandomFlight(const RandomFlightSpec& spec, uint64_t seed);
  BodyVelocity next(const World& world, const EnvState& state);

 private:
  RandomFlightSpec spec_;
  Rng rng_;
  double forward_, yaw_, lateral_;  // normalised, in [-1, 1]
};

}  // namespace dcuprl

// What a set of evaluation episodes says: success and crash counts, the Wilson 95% interval of the success
// rate (evaluation noise only, not training-seed variance), and the motion measures that tell flying from
// hovering (the reward pays for staying alive, so a stationary policy scores 100%).
#pragma once
#include <cstdint>
#include <vector>

#include "rl_train/episode_runner.h"

namespace dcuprl {

struct Interval {
  double lo = 0, hi = 0;
};

constexpr double kZ95 = 1.959963984540054;

// Wilson score interval of k successes in n trials; [0, 1] when n == 0.
Interval wilson_interval(int64_t k, int64_t n, double z = kZ95);

constexpr double kHoveringSpeedMS = 0.05;      // below this mean speed a method is marked hovering

struct EvalStats {
  int64_t episodes = 0, successes = 0, crashes = 0, moving_successes = 0, steps = 0;
  double success_rate = 0, crash_rate = 0, moving_success_rate = 0;
  Interval success_ci, moving_success_ci;
  double mean_return = 0, mean_steps = 0, mean_path_m = 0, mean_speed_m_s = 0, mean_net_displacement_m = 0,
         mean_cells = 0;
  bool hovering = false;
};

// dt_s: the control period (speed = path length / (steps dt)).
EvalStats summarize(const std::vector<EpisodeOutcome>& episodes, double dt_s);

// Trailing moving average over `window` values (shorter at the start).
std::vector<double> moving_average(const std::vector<double>& values, int window);

}  // namespace dcuprl

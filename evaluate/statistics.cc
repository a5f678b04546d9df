#include "evaluate/statistics.h"

#include <algorithm>
#include <cmath>

namespace dcuprl {

Interval wilson_interval(int64_t k, int64_t n, double z) {
  if (n <= 0) return {0, 1};
  const double nn = static_cast<double>(n), p = static_cast<double>(k) / nn, z2 = z * z;
  const double denom = 1 + z2 / nn;
  const double centre = (p + z2 / (2 * nn)) / denom;
  const double half = z * std::sqrt(p * (1 - p) / nn + z2 / (4 * nn * nn)) / denom;
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

EvalStats summarize(const std::vector<EpisodeOutcome>& episodes, double dt_s) {
  EvalStats s;
  s.episodes = static_cast<int64_t>(episodes.size());
  if (episodes.empty()) {
    s.success_ci = s.moving_success_ci = wilson_interval(0, 0);
    return s;
  }
  double speed = 0;
  for (const EpisodeOutcome& e : episodes) {
    s.successes += e.success;
    s.crashes += e.crashed;
    s.moving_successes += is_moving_success(e);
    s.steps += e.steps;
    s.mean_return += e.episode_return;
    s.mean_path_m += e.path_length_m;
    s.mean_net_displacement_m += e.net_displacement_m;
    s.mean_cells += static_cast<double>(e.cells_visited);
    speed += e.steps > 0 ? e.path_length_m / (static_cast<double>(e.steps) * dt_s) : 0.0;
  }
  const double n = static_cast<double>(s.episodes);
  s.success_rate = static_cast<double>(s.successes) / n;
  s.crash_rate = static_cast<double>(s.crashes) / n;
  s.success_ci = wilson_interval(s.successes, s.episodes);
  s.moving_success_rate = static_cast<double>(s.moving_successes) / n;
  s.moving_success_ci = wilson_interval(s.moving_successes, s.episodes);
  s.mean_return /= n;
  s.mean_steps = static_cast<double>(s.steps) / n;
  s.mean_path_m /= n;
  s.mean_net_displacement_m /= n;
  s.mean_cells /= n;
  s.mean_speed_m_s = speed / n;
  s.hovering = s.mean_speed_m_s < kHoveringSpeedMS;
  return s;
}

std::vector<double> moving_average(const std::vector<double>& values, int window) {
  std::vector<double> out(values.size());
  double sum = 0;
  for (size_t i = 0; i < values.size(); ++i) {
    sum += values[i];
    if (i >= static_cast<size_t>(window)) sum -= values[i - static_cast<size_t>(window)];
    out[i] = sum / static_cast<double>(std::min<size_t>(i + 1, static_cast<size_t>(window)));
  }
  return out;
}

}  // namespace dcuprl

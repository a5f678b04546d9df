#include "collect/env.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace dcuprl {

namespace {
// kind speed: the share of the alive reward a forward speed earns.
double speed_reward_fraction(const WorldSpec& spec, double forward_m_s) {
  const double target = spec.reward.speed_target_m_s > 0 ? spec.reward.speed_target_m_s : spec.vehicle.max_linear_m_s;
  return std::min(forward_m_s, target) / target;
}
}  // namespace

int64_t coverage_cell(double x, double y, double cell_m) {
  const int64_t i = static_cast<int64_t>(std::floor(x / cell_m)), j = static_cast<int64_t>(std::floor(y / cell_m));
  return (i + (1 << 20)) * (int64_t(1) << 21) + (j + (1 << 20));
}

void reset_env(const World& world, EnvState& state, uint64_t episode_seed, int64_t max_steps) {
  const WorldSpec& spec = world.spec();
  Rng spawn_rng(derive_seed(episode_seed, "spawn"));
  state = EnvState();
  state.episode_seed = episode_seed;
  state.max_steps = max_steps;
  state.actuation_rng = Rng(derive_seed(episode_seed, "actuation"));
  for (int attempt = 0; attempt < 1000; ++attempt) {
    const double r = spec.spawn.position_noise_m * std::sqrt(spawn_rng.uniform());
    const double phi = spawn_rng.uniform(0, 2 * M_PI);
    const double yaw = spec.spawn.yaw_rad + spawn_rng.uniform(-spec.spawn.yaw_noise_rad, spec.spawn.yaw_noise_rad);
    VehicleState v{spec.spawn.position.x() + r * std::cos(phi), spec.spawn.position.y() + r * std::sin(phi),
                   spec.spawn.position.z(), wrap_angle(yaw)};
    const Eigen::Vector3d p(v.x, v.y, v.z);
    const ClearanceQuery q = world.clearance(p);
    if (q.clearance_m >= spec.spawn.min_clearance_m && !world.inside_obstacle(p)) {
      state.vehicle = v;
      state.clearance_m = q.clearance_m;
      state.visited_cells.insert(coverage_cell(v.x, v.y, spec.reward.coverage_cell_m));
      return;
    }
  }
  throw InputError(spec.source + ": spawn: no spawn with clearance >= " + std::to_string(spec.spawn.min_clearance_m) +
                   " m found within spawn.position_noise_m of spawn.position");
}

PathCheck check_path(const World& world, const VehicleState& from, double clearance_at_start,
                     const BodyVelocity& velocity, double dt_s, double substep_m, double threshold_m) {
  PathCheck check;
  const double travel = path_speed(velocity) * dt_s;
  const int substeps = std::max(1, static_cast<int>(std::ceil(travel / substep_m - 1e-9)));
  const double step_len = travel / substeps;
  double safe_until = clearance_at_start - threshold_m;  // path length proven safe so far
  for (int k = 1; k <= substeps; ++k) {
    const double s = k * step_len;
    const bool last = k == substeps;
    // A sub-step closer to the last checked point than (clearance - threshold) cannot be below threshold.
    if (!last && s < safe_until) continue;
    const double fraction = static_cast<double>(k) / substeps;
    VehicleState p = integrate(from, velocity, fraction * dt_s);
    check.at_end = world.clearance({p.x, p.y, p.z});
    const double clearance = check.at_end.clearance_m;
    if (clearance < threshold_m) {
      check.crashed = true;
      check.fraction = fraction;
      return check;
    }
    safe_until = s + (clearance - threshold_m);
  }
  check.fraction = 1.0;
  return check;
}

StepResult step_env_velocity(const World& world, EnvState& state, const BodyVelocity& velocity) {
  if (state.done()) throw RunError("step_env: the episode has ended; call reset_env first");
  const WorldSpec& spec = world.spec();
  const double dt = spec.vehicle.dt_s;
  const PathCheck check = check_path(world, state.vehicle, state.clearance_m, velocity, dt, spec.vehicle.substep_m,
                                     spec.reward.crash_clearance_m);
  state.vehicle = integrate(state.vehicle, velocity, check.fraction * dt);
  state.path_length_m += path_speed(velocity) * dt * check.fraction;
  state.clearance_m = check.at_end.clearance_m;
  state.step += 1;
  StepResult result;
  result.clearance_m = state.clearance_m;
  if (check.crashed) {
    state.crashed = true;
    state.crash_mesh = check.at_end.mesh;
    result.crashed = true;
    result.reward = spec.reward.crash_reward;
  } else {
    // kind speed: the alive reward paid in proportion to the forward speed up to the target pace, so hovering
    // earns nothing and flying faster than the target earns no more.
    result.reward = spec.reward.kind == "speed" ? spec.reward.step_reward * speed_reward_fraction(spec, velocity.forward_m_s)
                                                : spec.reward.step_reward;
    const bool new_cell =
        state.visited_cells.insert(coverage_cell(state.vehicle.x, state.vehicle.y, spec.reward.coverage_cell_m)).second;
    if (spec.reward.kind == "coverage" && new_cell) result.reward += spec.reward.coverage_reward;
    const RewardSpec& r = spec.reward;
    if (r.near_clearance_m > 0 && state.clearance_m < r.near_clearance_m) {
      result.reward -= r.near_penalty * (r.near_clearance_m - state.clearance_m) / (r.near_clearance_m - r.crash_clearance_m);
    }
    if (state.step >= (state.max_steps > 0 ? state.max_steps : spec.max_steps)) {
      state.time_limit = true;
      result.time_limit = true;
    }
  }
  state.episode_return += result.reward;
  return result;
}

StepResult step_env(const World& world, EnvState& state, double a0, double a1) {
  const double sigma = world.spec().vehicle.actuation_noise;
  if (sigma > 0) {
    a0 += sigma * state.actuation_rng.normal();
    a1 += sigma * state.actuation_rng.normal();
  }
  return step_env_velocity(world, state, velocity_from_action(a0, a1, world.spec().vehicle));
}

}  // namespace dcuprl

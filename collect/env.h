// One environment instance (the MuJoCo `mjData`): vehicle state, step count, per-episode random streams.
// reset() and step() are functions of (World, EnvState): many states share one World.
//
// Reward and termination are the paper's: +step_reward while the clearance stays >= crash_clearance_m,
// crash_reward and the end of the episode when it drops below at any sub-step of the control period.
// The world's reward block may scale the alive reward by speed or add coverage (kinds) and a near penalty.
// Episodes are cut at max_steps (a time limit, not a terminal state).
#pragma once
#include <cstdint>
#include <unordered_set>

#include "collect/vehicle.h"
#include "collect/world.h"
#include "core/rng.h"

namespace dcuprl {

struct EnvState {
  VehicleState vehicle;
  uint64_t episode_seed = 0;
  int64_t step = 0;
  int64_t max_steps = 0;     // the episode's step limit (a time limit); 0: the world's episode.max_steps
  double clearance_m = 0;   // at the current frame
  bool crashed = false;
  bool time_limit = false;
  int crash_mesh = -1;
  double path_length_m = 0;
  double episode_return = 0;
  Rng actuation_rng;
  std::unordered_set<int64_t> visited_cells;  // for coverage reward and reports
  bool done() const { return crashed || time_limit; }
};

struct StepResult {
  double reward = 0;
  bool crashed = false;
  bool time_limit = false;
  double clearance_m = 0;
};

// Draws a spawn from (episode seed, "spawn") until its clearance is >= spawn.min_clearance_m.
// max_steps > 0 replaces the world's episode.max_steps for this episode.
void reset_env(const World& world, EnvState& state, uint64_t episode_seed, int64_t max_steps = 0);
// The agent's step: normalised action in [-1, 1]^2 plus actuation noise, mapped to velocities.
StepResult step_env(const World& world, EnvState& state, double a0, double a1);
// A step with explicit body velocities and no noise (collect's random flight).
StepResult step_env_velocity(const World& world, EnvState& state, const BodyVelocity& velocity);

// Checks the path from `from` under `velocity` for dt seconds at sub-steps of at most substep_m.
// Returns the fraction of the period travelled before the first sub-step below `threshold_m` (1 if none)
// and the clearance at that sub-step. Sub-steps are skipped where the clearance already proves them safe
// (clearance is 1-Lipschitz along the path), which gives the same answer as checking every one.
struct PathCheck {
  bool crashed = false;
  double fraction = 1.0;
  ClearanceQuery at_end;  // at the crash sub-step or the end of the period
};
PathCheck check_path(const World& world, const VehicleState& from, double clearance_at_start,
                     const BodyVelocity& velocity, double dt_s, double substep_m, double threshold_m);

int64_t coverage_cell(double x, double y, double cell_m);

}  // namespace dcuprl

// Deterministic episodes of a batched policy in a vector env: every listed seed runs in its own env instance,
// all in lockstep, observations stacked per instance (reset fills the stack with the first frame) and the
// policy called once per step on the whole live batch. Used by rl_train's periodic evaluation and evaluate.
#pragma once
#include <cstdint>
#include <functional>
#include <vector>

namespace dcuprl {

class VectorEnv;
class ObservationSource;

struct EpisodeOutcome {
  uint64_t seed = 0;
  double episode_return = 0;
  int64_t steps = 0;
  bool crashed = false, success = false;  // success: the step limit reached without a crash
  double path_length_m = 0, min_clearance_m = 0;
  double net_displacement_m = 0;  // start to end, in the plane
  int64_t cells_visited = 0;      // 0.5 m grid cells (the world's coverage grid)
  int crash_mesh = -1;            // index into World::meshes(), -1 without a crash
};

constexpr double kMovingSuccessPathM = 10.0;  // "moving success": success with a path of at least this
// A success that also flew: the reward pays for staying alive, so hovering to the limit is a success.
inline bool is_moving_success(const EpisodeOutcome& o) { return o.success && o.path_length_m >= kMovingSuccessPathM; }

// What an episode went through, frame by frame (T = steps): evaluate stores it.
struct EpisodeTrace {
  std::vector<double> pose;       // [T+1, 4] x, y, z, yaw at each frame
  std::vector<float> action;      // [T, 2] normalised, as the policy gave them (noise is the env's)
  std::vector<float> reward;      // [T]
  std::vector<float> clearance;   // [T+1] metres, at each frame
  std::vector<uint8_t> observation;  // [T, frame_bytes] the frames acted on (only when frames are recorded)
  std::vector<uint8_t> rgb;          // [T, H, W, 3] likewise
};

// obs [n, stack * C, S, S] -> actions [n, 2] in [-1, 1].
using BatchPolicy = std::function<void(const uint8_t* obs, int64_t n, float* actions)>;
// The same with the env instances the rows belong to (policies that need per-episode state, e.g. random).
using EnvBatchPolicy = std::function<void(const uint8_t* obs, const std::vector<int>& envs, float* actions)>;

struct EpisodeRunOptions {
  int64_t max_steps = 0;  // 0: the world's limit
  int stack = 3;
  bool observe = true;    // false: no frames at all (policies that ignore them; obs is then null)
  bool record_traces = false;       // on_done gets each episode's trace (else an empty one)
  std::vector<bool> record_frames;  // per seed: the trace also keeps observation and RGB frames
  // Or decided as episodes run (asked at each step of seed i; the answer must hold for the whole episode).
  std::function<bool(size_t i)> record_frames_when;
  // Called as each episode ends (i: its index in seeds), in the order they end.
  std::function<void(size_t i, const EpisodeOutcome& outcome, EpisodeTrace& trace)> on_done;
  std::function<bool()> stop;  // polled every step: true returns early, unfinished episodes left out
  // 2: the instances run as two waves (the first and the second half), one wave's env step (physics and
  // rendering, on the env's workers) beside the other's observation and policy (on the calling thread), so
  // the policy and the observation source see at most half the instances at a time. on_done still runs on
  // the calling thread. Episodes are those of 1 wherever a network's result for a row does not depend on
  // the rows beside it.
  int waves = 1;
};

// Any number of seeds over env.size() instances: an instance whose episode ends starts the next seed, so
// the batch stays full until the last episodes. Episode i runs the same alone or among others (networks at
// a fixed batch). Episodes end on a crash or after max_steps steps. source may be null when !observe.
std::vector<EpisodeOutcome> run_episodes(VectorEnv& env, ObservationSource* source, const std::vector<uint64_t>& seeds,
                                         const EpisodeRunOptions& options, const EnvBatchPolicy& policy);
std::vector<EpisodeOutcome> run_episodes(VectorEnv& env, ObservationSource& source, const std::vector<uint64_t>& seeds,
                                         int64_t max_steps, int stack, const BatchPolicy& policy);

}  // namespace dcuprl

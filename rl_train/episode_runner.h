// Deterministic episodes of a batched policy in a vector env: every listed seed runs in its own env instance,
// all in lockstep, observations stacked per instance (reset fills the stack with the first frame) and the
// policy called once per step on the whole live batch. Used by rl_train's periodic evaluation.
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
};

// obs [n, stack * C, S, S] -> actions [n, 2] in [-1, 1].
using BatchPolicy = std::function<void(const uint8_t* obs, int64_t n, float* actions)>;

// env.size() >= seeds.size(); episodes end on a crash or after max_steps steps (0: the world's limit).
std::vector<EpisodeOutcome> run_episodes(VectorEnv& env, ObservationSource& source, const std::vector<uint64_t>& seeds,
                                         int64_t max_steps, int stack, const BatchPolicy& policy);

}  // namespace dcuprl

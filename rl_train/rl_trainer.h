// rl_train as a library call: Algorithm 1 of the paper. One env acts (stochastic policy after the initial
// random steps), every step adds a frame to the replay and runs `updates_per_step` agent updates; every
// eval_every steps a deterministic evaluation of eval_episodes fixed validation seeds (derived from the
// training seed, never evaluate's test seeds) goes to the registry and <out>/eval.csv, and best/ keeps the
// agent of the best one by rl.best_by. Checkpoints (agent, optimizers, replay in HDF5, counters) every checkpoint_every steps,
// at the end and on SIGINT/SIGTERM; --resume continues bit-exactly (every random draw is derived from
// (seed, purpose, step), and the open episode is re-flown from its recorded actions).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "collect/world_spec.h"
#include "depth_train/depth_model.h"
#include "rl_train/agent.h"
#include "rl_train/replay_buffer.h"
#include "rl_train/training_log.h"

namespace dcuprl {

class Config;

struct MethodSpec {
  std::string name;
  bool rgb = false, curl = true, prioritized = true;
};
// depth_cuprl | curl_depth | curl_rgb | sac_cnn_prio; InputError otherwise.
MethodSpec method_spec(const std::string& name);

// What makes one periodic evaluation better than another for best/.
enum class BestBy {
  mean_return,     // the highest mean return (ties: the earlier)
  moving_success,  // the most moving successes (success and >= 10 m of path), then the highest mean return
};

struct RlSettings {
  MethodSpec method;
  int64_t steps = 100000;
  int batch_size = 128;
  int64_t init_random_steps = 1000;
  int updates_per_step = 1;
  int64_t eval_every = 1000;
  int eval_episodes = 10;
  DepthGraph depth_graph = DepthGraph::eager;  // depth.inference_graph: how the depth network runs
  BestBy best_by = BestBy::mean_return;
  int64_t max_episode_steps = 0;  // 0: the world's limit (control periods, whatever the action repeat)
  int action_repeat = 1;          // control periods an action is held (steps, eval_every: decisions)
  int64_t checkpoint_every = 5000;
  int stack = 3;
  AgentOptions agent;
  ReplayOptions replay;
  RewardEdit reward_edit;  // the profile's rl.reward over the world's reward (none: the world's)
};

// The validation seeds of the periodic evaluation: derived from the training seed under their own purpose,
// so they never coincide with evaluate's test seeds (evaluate_episode_seed).
std::vector<uint64_t> validation_episode_seeds(uint64_t training_seed, int episodes);

// Whether evaluation e replaces best, the evaluation best/ holds (none yet: moving_successes -1 and
// mean_return -inf).
bool better_evaluation(BestBy by, const EvalPoint& e, const EvalPoint& best);

// Keys rl.* of the config (REFERENCE.md defaults); method from --method.
RlSettings read_rl_settings(const Config& config, const std::string& method);

// The replay options a run uses: rl.per.beta_samplings 0 (the default) becomes the run's number of updates,
// (steps - init_random_steps) x updates_per_step, so that beta reaches beta_end at the end of any run.
ReplayOptions replay_options_for_run(const RlSettings& settings);
int64_t run_updates(const RlSettings& settings);  // (steps - init_random_steps) x updates_per_step, at least 1

struct RlRequest {
  std::string world = "stage1", out, depth_model, depth_source = "model";  // model | groundtruth
  std::string registry_path = "runs/registry.sqlite", device = "cpu";
  uint64_t seed = 1;
  bool resume = false;
  bool quiet = false;  // no summary table on stdout (tests)
};

struct RlSummary {
  int64_t steps = 0, updates = 0, episodes = 0;
  double steps_per_s = 0;
  std::vector<EvalPoint> curve;
};

RlSummary run_rl_training(const RlSettings& settings, const RlRequest& request, const std::string& config_json);
// <out>/eval.csv as evaluation points.
std::vector<EvalPoint> read_learning_curve(const std::string& eval_csv);
// The learning-curve table rl_train prints at the end.
std::string format_learning_curve(const RlSummary& summary);

}  // namespace dcuprl

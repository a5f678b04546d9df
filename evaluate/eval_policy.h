// The policies evaluate runs: a trained agent from its rl_train folder (rl_train/agent_checkpoint.h resolves
// which weights and the depth model it was trained on), or a baseline that needs no training: random
// (i.i.d. uniform actions from the episode's seed), circle (a = (+1, +1)) and stationary (a = (-1, 0)).
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "depth_train/precision.h"
#include "rl_train/agent_checkpoint.h"
#include "rl_train/episode_runner.h"
#include "rl_train/observation_source.h"

namespace dcuprl {

class VectorEnv;

class EvalPolicy {
 public:
  virtual ~EvalPolicy() = default;
  virtual std::string name() const = 0;   // method or baseline name
  virtual std::string input() const = 0;  // predicted depth | ground-truth depth | RGB | none
  virtual bool observes() const = 0;
  virtual FrameKind frame_kind() const { return FrameKind::groundtruth_depth; }
  virtual int obs_size() const { return 0; }
  virtual int stack() const { return 3; }
  virtual int action_repeat() const { return 1; }  // control periods an action is held (the agent's training)
  // obs [envs.size(), stack * C, S, S] (null when !observes()) -> actions [envs.size(), 2].
  virtual void act(const VectorEnv& env, const uint8_t* obs, const std::vector<int>& envs, float* actions) = 0;
};

// random | circle | stationary; InputError otherwise.
std::unique_ptr<EvalPolicy> make_baseline_policy(const std::string& name);
// The agent's deterministic (mean) action, always run at batch `batch` (padded) so that an episode's
// actions do not depend on how many others run beside it. With sampled_actions, the action the agent
// trained with instead: tanh of a draw from its actor's Gaussian, the noise from (episode seed, step), so
// that episodes stay reproducible and independent of the batch; its input() says "..., sampled actions".
std::unique_ptr<EvalPolicy> make_agent_policy(const AgentCheckpoint& checkpoint, const std::string& depth_source,
                                              int batch, const std::string& device, Precision precision,
                                              bool sampled_actions = false);

}  // namespace dcuprl

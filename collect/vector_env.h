// N environments over one shared World, stepped in lockstep on a worker pool: a batch of actions in, a
// batch of frames (contiguous [N,H,W,3] RGB and [N,H,W] depth) out, so networks can run batched. Each
// instance owns its random streams, so an episode's result does not depend on its batch neighbours.
#pragma once
#include <memory>
#include <vector>

#include "collect/env.h"
#include "core/threads.h"

namespace dcuprl {

class VectorEnv {
 public:
  VectorEnv(std::shared_ptr<const World> world, int num_envs, int threads);

  int size() const { return static_cast<int>(states_.size()); }
  const World& world() const { return *world_; }

  // Resets the listed instances and renders their first frames; max_steps > 0 replaces the world's limit.
  void reset(const std::vector<int>& envs, const std::vector<uint64_t>& episode_seeds, int64_t max_steps = 0);
  // Off: reset and step skip the renderer (policies that ignore observations); frames keep old contents.
  void set_rendering(bool on) { rendering_ = on; }
  bool rendering() const { return rendering_; }
  // Each step() holds the actions for k control periods (CURL's action repeat; fewer, longer decisions)
  // and renders once after them. last_step() then sums their rewards and keeps the lowest clearance;
  // EnvState::step still counts control periods.
  void set_action_repeat(int k);
  int action_repeat() const { return action_repeat_; }
  // actions: [N,2] normalised; instances whose episode has ended are left as they are.
  void step(const std::vector<float>& actions);
  // Steps only the listed instances (actions [N,2] indexed by instance); the others are left as they are.
  void step(const std::vector<float>& actions, const std::vector<int>& envs);

  const EnvState& state(int i) const { return states_[static_cast<size_t>(i)]; }
  const StepResult& last_step(int i) const { return results_[static_cast<size_t>(i)]; }
  const uint8_t* rgb(int i) const { return rgb_.data() + static_cast<size_t>(i) * frame_pixels_ * 3; }
  const float* depth(int i) const { return depth_.data() + static_cast<size_t>(i) * frame_pixels_; }
  const std::vector<uint8_t>& rgb_batch() const { return rgb_; }
  const std::vector<float>& depth_batch() const { return depth_; }

 private:
  std::shared_ptr<const World> world_;
  std::vector<EnvState> states_;
  std::vector<StepResult> results_;
  size_t frame_pixels_;
  std::vector<uint8_t> rgb_;
  std::vector<float> depth_;
  WorkerPool pool_;
  bool rendering_ = true;
  int action_repeat_ = 1;
};

}  // namespace dcuprl

#include "collect/vector_env.h"

#include <algorithm>
#include <string>

#include "core/error.h"

namespace dcuprl {

VectorEnv::VectorEnv(std::shared_ptr<const World> world, int num_envs, int threads)
    : world_(std::move(world)),
      states_(static_cast<size_t>(num_envs)),
      results_(static_cast<size_t>(num_envs)),
      frame_pixels_(static_cast<size_t>(world_->camera().width) * world_->camera().height),
      rgb_(static_cast<size_t>(num_envs) * frame_pixels_ * 3),
      depth_(static_cast<size_t>(num_envs) * frame_pixels_),
      pool_(threads) {
  if (num_envs <= 0) throw InputError("VectorEnv: the number of environments must be positive");
}

void VectorEnv::reset(const std::vector<int>& envs, const std::vector<uint64_t>& episode_seeds, int64_t max_steps) {
  if (envs.size() != episode_seeds.size()) throw RunError("VectorEnv::reset: one seed per environment");
  pool_.parallel_for(envs.size(), [&](size_t k, int) {
    const int i = envs[k];
    reset_env(*world_, states_.at(static_cast<size_t>(i)), episode_seeds[k], max_steps);
    results_[static_cast<size_t>(i)] = StepResult{0, false, false, states_[static_cast<size_t>(i)].clearance_m};
    if (rendering_) world_->render(states_[static_cast<size_t>(i)].vehicle, rgb_.data() + static_cast<size_t>(i) * frame_pixels_ * 3,
                   depth_.data() + static_cast<size_t>(i) * frame_pixels_);
  });
}

void VectorEnv::set_action_repeat(int k) {
  if (k < 1) throw InputError("action repeat must be >= 1, found " + std::to_string(k));
  action_repeat_ = k;
}

void VectorEnv::step(const std::vector<float>& actions) {
  std::vector<int> all(states_.size());
  for (size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
  step(actions, all);
}

void VectorEnv::step(const std::vector<float>& actions, const std::vector<int>& envs) {
  if (actions.size() != states_.size() * 2) throw RunError("VectorEnv::step: expected [N,2] actions");
  pool_.parallel_for(envs.size(), [&](size_t k, int) {
    const size_t i = static_cast<size_t>(envs[k]);
    EnvState& s = states_.at(i);
    if (s.done()) return;
    StepResult held = step_env(*world_, s, actions[2 * i], actions[2 * i + 1]);
    for (int k = 1; k < action_repeat_ && !s.done(); ++k) {
      const StepResult next = step_env(*world_, s, actions[2 * i], actions[2 * i + 1]);
      held.reward += next.reward;
      held.crashed = next.crashed;
      held.time_limit = next.time_limit;
      held.clearance_m = std::min(held.clearance_m, next.clearance_m);
    }
    results_[i] = held;
    if (rendering_) world_->render(s.vehicle, rgb_.data() + i * frame_pixels_ * 3, depth_.data() + i * frame_pixels_);
  });
}

}  // namespace dcuprl

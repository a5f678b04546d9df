#include "rl_train/episode_runner.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>

#include "collect/vector_env.h"
#include "rl_train/observation_source.h"

namespace dcuprl {

std::vector<EpisodeOutcome> run_episodes(VectorEnv& env, ObservationSource& source, const std::vector<uint64_t>& seeds,
                                         int64_t max_steps, int stack, const BatchPolicy& policy) {
  const size_t n = seeds.size(), fb = source.frame_bytes(), sb = fb * static_cast<size_t>(stack);
  if (static_cast<size_t>(env.size()) < n) throw std::logic_error("run_episodes: fewer env instances than seeds");
  std::vector<int> all(n);
  for (size_t i = 0; i < n; ++i) all[i] = static_cast<int>(i);
  env.reset(all, seeds, max_steps);
  std::vector<EpisodeOutcome> out(n);
  std::vector<uint8_t> stacks(n * sb), frames(n * fb), live_obs;
  source.observe(env, all, frames.data());
  for (size_t i = 0; i < n; ++i) {
    out[i].seed = seeds[i];
    out[i].min_clearance_m = env.state(static_cast<int>(i)).clearance_m;
    for (int s = 0; s < stack; ++s) std::memcpy(stacks.data() + i * sb + static_cast<size_t>(s) * fb, frames.data() + i * fb, fb);
  }
  std::vector<int> live = all;
  std::vector<float> actions(static_cast<size_t>(env.size()) * 2, 0.f), live_actions;
  while (!live.empty()) {
    live_obs.resize(live.size() * sb);
    for (size_t k = 0; k < live.size(); ++k) std::memcpy(live_obs.data() + k * sb, stacks.data() + static_cast<size_t>(live[k]) * sb, sb);
    live_actions.resize(live.size() * 2);
    policy(live_obs.data(), static_cast<int64_t>(live.size()), live_actions.data());
    std::fill(actions.begin(), actions.end(), 0.f);
    for (size_t k = 0; k < live.size(); ++k) {
      actions[2 * static_cast<size_t>(live[k])] = live_actions[2 * k];
      actions[2 * static_cast<size_t>(live[k]) + 1] = live_actions[2 * k + 1];
    }
    env.step(actions);
    std::vector<int> still;
    for (int i : live) {
      const EnvState& st = env.state(i);
      EpisodeOutcome& o = out[static_cast<size_t>(i)];
      o.episode_return += env.last_step(i).reward;
      o.steps += 1;
      o.min_clearance_m = std::min(o.min_clearance_m, env.last_step(i).clearance_m);
      o.path_length_m = st.path_length_m;
      if (st.crashed) {
        o.crashed = true;
      } else if (st.time_limit) {
        o.success = true;
      } else {
        still.push_back(i);
      }
    }
    live = still;
    if (live.empty()) break;
    frames.resize(live.size() * fb);
    source.observe(env, live, frames.data());
    for (size_t k = 0; k < live.size(); ++k) {
      uint8_t* st = stacks.data() + static_cast<size_t>(live[k]) * sb;
      std::memmove(st, st + fb, sb - fb);  // oldest out, newest in
      std::memcpy(st + sb - fb, frames.data() + k * fb, fb);
    }
  }
  return out;
}

}  // namespace dcuprl

#include "rl_train/episode_runner.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "collect/vector_env.h"
#include "rl_train/observation_source.h"

namespace dcuprl {

namespace {

void record_frame(const VectorEnv& env, int i, const uint8_t* frame, size_t frame_bytes, bool frames, EpisodeTrace& t) {
  const EnvState& st = env.state(i);
  t.pose.insert(t.pose.end(), {st.vehicle.x, st.vehicle.y, st.vehicle.z, st.vehicle.yaw});
  t.clearance.push_back(static_cast<float>(st.clearance_m));
  if (!frames) return;
  const auto& cam = env.world().camera();
  const size_t rgb_bytes = static_cast<size_t>(cam.width) * static_cast<size_t>(cam.height) * 3;
  if (frame) t.observation.insert(t.observation.end(), frame, frame + frame_bytes);
  t.rgb.insert(t.rgb.end(), env.rgb(i), env.rgb(i) + rgb_bytes);
}

}  // namespace

std::vector<EpisodeOutcome> run_episodes(VectorEnv& env, ObservationSource* source, const std::vector<uint64_t>& seeds,
                                         const EpisodeRunOptions& opt, const EnvBatchPolicy& policy) {
  const size_t n = seeds.size();
  if (static_cast<size_t>(env.size()) < n) throw std::logic_error("run_episodes: fewer env instances than seeds");
  if (opt.observe && !source) throw std::logic_error("run_episodes: observing needs an observation source");
  const size_t fb = opt.observe ? source->frame_bytes() : 0, sb = fb * static_cast<size_t>(opt.stack);
  auto frames_of = [&](size_t i) { return i < opt.record_frames.size() && opt.record_frames[i]; };
  std::vector<int> all(n);
  for (size_t i = 0; i < n; ++i) all[i] = static_cast<int>(i);
  env.set_rendering(opt.observe || std::any_of(opt.record_frames.begin(), opt.record_frames.end(), [](bool b) { return b; }));
  env.reset(all, seeds, opt.max_steps);
  if (opt.traces) opt.traces->assign(n, EpisodeTrace());
  std::vector<EpisodeOutcome> out(n);
  std::vector<uint8_t> stacks(n * sb), frames(n * fb), live_obs;
  if (opt.observe) source->observe(env, all, frames.data());
  std::vector<std::array<double, 2>> start(n);
  for (size_t i = 0; i < n; ++i) {
    const EnvState& st = env.state(static_cast<int>(i));
    out[i].seed = seeds[i];
    out[i].min_clearance_m = st.clearance_m;
    start[i] = {st.vehicle.x, st.vehicle.y};
    for (int s = 0; s < opt.stack; ++s) std::memcpy(stacks.data() + i * sb + static_cast<size_t>(s) * fb, frames.data() + i * fb, fb);
    if (opt.traces) record_frame(env, static_cast<int>(i), opt.observe ? frames.data() + i * fb : nullptr, fb, frames_of(i), (*opt.traces)[i]);
  }
  std::vector<int> live = all;
  std::vector<float> actions(static_cast<size_t>(env.size()) * 2, 0.f), live_actions;
  while (!live.empty()) {
    live_obs.resize(live.size() * sb);
    for (size_t k = 0; k < live.size(); ++k) std::memcpy(live_obs.data() + k * sb, stacks.data() + static_cast<size_t>(live[k]) * sb, sb);
    live_actions.resize(live.size() * 2);
    policy(opt.observe ? live_obs.data() : nullptr, live, live_actions.data());
    std::fill(actions.begin(), actions.end(), 0.f);
    for (size_t k = 0; k < live.size(); ++k) {
      actions[2 * static_cast<size_t>(live[k])] = live_actions[2 * k];
      actions[2 * static_cast<size_t>(live[k]) + 1] = live_actions[2 * k + 1];
    }
    env.step(actions);
    std::vector<int> still;
    for (size_t k = 0; k < live.size(); ++k) {
      const int i = live[k];
      const EnvState& st = env.state(i);
      const StepResult& r = env.last_step(i);
      EpisodeOutcome& o = out[static_cast<size_t>(i)];
      o.episode_return += r.reward;
      o.steps += 1;
      o.min_clearance_m = std::min(o.min_clearance_m, r.clearance_m);
      o.path_length_m = st.path_length_m;
      if (opt.traces) {
        EpisodeTrace& t = (*opt.traces)[static_cast<size_t>(i)];
        t.action.insert(t.action.end(), {live_actions[2 * k], live_actions[2 * k + 1]});
        t.reward.push_back(static_cast<float>(r.reward));
      }
      if (st.done()) {
        o.crashed = st.crashed;
        o.success = !st.crashed;
        o.crash_mesh = st.crashed ? st.crash_mesh : -1;
        o.net_displacement_m = std::hypot(st.vehicle.x - start[static_cast<size_t>(i)][0], st.vehicle.y - start[static_cast<size_t>(i)][1]);
        o.cells_visited = static_cast<int64_t>(st.visited_cells.size());
        // The last frame is recorded without its observation (the agent never sees it).
        if (opt.traces) record_frame(env, i, nullptr, fb, false, (*opt.traces)[static_cast<size_t>(i)]);
      } else {
        still.push_back(i);
      }
    }
    live = still;
    if (live.empty()) break;
    frames.resize(live.size() * fb);
    if (opt.observe) source->observe(env, live, frames.data());
    for (size_t k = 0; k < live.size(); ++k) {
      uint8_t* st = stacks.data() + static_cast<size_t>(live[k]) * sb;
      std::memmove(st, st + fb, sb - fb);  // oldest out, newest in
      std::memcpy(st + sb - fb, frames.data() + k * fb, fb);
      if (opt.traces) {
        record_frame(env, live[k], opt.observe ? frames.data() + k * fb : nullptr, fb, frames_of(static_cast<size_t>(live[k])),
                     (*opt.traces)[static_cast<size_t>(live[k])]);
      }
    }
  }
  env.set_rendering(true);
  return out;
}

std::vector<EpisodeOutcome> run_episodes(VectorEnv& env, ObservationSource& source, const std::vector<uint64_t>& seeds,
                                         int64_t max_steps, int stack, const BatchPolicy& policy) {
  EpisodeRunOptions opt;
  opt.max_steps = max_steps;
  opt.stack = stack;
  return run_episodes(env, &source, seeds, opt,
                      [&](const uint8_t* obs, const std::vector<int>& envs, float* a) {
                        policy(obs, static_cast<int64_t>(envs.size()), a);
                      });
}

}  // namespace dcuprl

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
  const size_t n = seeds.size(), slots = std::min(n, static_cast<size_t>(env.size()));
  if (opt.observe && !source) throw std::logic_error("run_episodes: observing needs an observation source");
  const size_t fb = opt.observe ? source->frame_bytes() : 0, sb = fb * static_cast<size_t>(opt.stack);
  const bool tracing = opt.record_traces || opt.traces;
  auto frames_of = [&](size_t i) { return i < opt.record_frames.size() && opt.record_frames[i]; };
  env.set_rendering(opt.observe || std::any_of(opt.record_frames.begin(), opt.record_frames.end(), [](bool b) { return b; }));
  if (opt.traces) opt.traces->assign(n, EpisodeTrace());
  std::vector<EpisodeTrace> traces(tracing ? n : 0);
  std::vector<EpisodeOutcome> out(n);
  std::vector<std::array<double, 2>> start(n);
  std::vector<size_t> episode_of(static_cast<size_t>(env.size()), 0);  // instance -> index into seeds
  std::vector<uint8_t> stacks(static_cast<size_t>(env.size()) * sb), frames, live_obs;
  std::vector<float> actions(static_cast<size_t>(env.size()) * 2, 0.f), live_actions;
  size_t next = 0;

  // Starts the next seeds on `fresh` instances and observes them and the continuing `still` ones in one
  // batch; returns the instances now live.
  auto observe = [&](const std::vector<int>& still, const std::vector<int>& fresh) {
    if (!fresh.empty()) {
      std::vector<uint64_t> s;
      for (int slot : fresh) {
        episode_of[static_cast<size_t>(slot)] = next;
        s.push_back(seeds[next++]);
      }
      env.reset(fresh, s, opt.max_steps);
    }
    std::vector<int> all = still;
    all.insert(all.end(), fresh.begin(), fresh.end());
    frames.resize(all.size() * fb);
    if (opt.observe) source->observe(env, all, frames.data());
    for (size_t k = 0; k < all.size(); ++k) {
      const int slot = all[k];
      const size_t e = episode_of[static_cast<size_t>(slot)];
      uint8_t* st = stacks.data() + static_cast<size_t>(slot) * sb;
      const uint8_t* frame = frames.data() + k * fb;
      if (k < still.size()) {
        if (fb > 0) {  // no frames: no buffers (memcpy of null pointers is undefined even for 0 bytes)
          std::memmove(st, st + fb, sb - fb);  // oldest out, newest in
          std::memcpy(st + sb - fb, frame, fb);
        }
      } else {
        const EnvState& s = env.state(slot);
        out[e].seed = seeds[e];
        out[e].min_clearance_m = s.clearance_m;
        start[e] = {s.vehicle.x, s.vehicle.y};
        for (int j = 0; j < opt.stack && fb > 0; ++j) std::memcpy(st + static_cast<size_t>(j) * fb, frame, fb);
      }
      if (tracing) record_frame(env, slot, opt.observe ? frame : nullptr, fb, frames_of(e), traces[e]);
    }
    std::sort(all.begin(), all.end());
    return all;
  };

  std::vector<int> first(slots);
  for (size_t i = 0; i < slots; ++i) first[i] = static_cast<int>(i);
  std::vector<int> live = observe({}, first);
  while (!live.empty()) {
    if (opt.stop && opt.stop()) break;
    live_obs.resize(live.size() * sb);
    for (size_t k = 0; k < live.size() && sb > 0; ++k) {
      std::memcpy(live_obs.data() + k * sb, stacks.data() + static_cast<size_t>(live[k]) * sb, sb);
    }
    live_actions.resize(live.size() * 2);
    policy(opt.observe ? live_obs.data() : nullptr, live, live_actions.data());
    for (size_t k = 0; k < live.size(); ++k) {
      actions[2 * static_cast<size_t>(live[k])] = live_actions[2 * k];
      actions[2 * static_cast<size_t>(live[k]) + 1] = live_actions[2 * k + 1];
    }
    env.step(actions, live);
    std::vector<int> still, fresh;
    for (size_t k = 0; k < live.size(); ++k) {
      const int slot = live[k];
      const size_t e = episode_of[static_cast<size_t>(slot)];
      const EnvState& st = env.state(slot);
      const StepResult& r = env.last_step(slot);
      EpisodeOutcome& o = out[e];
      o.episode_return += r.reward;
      o.steps += 1;
      o.min_clearance_m = std::min(o.min_clearance_m, r.clearance_m);
      o.path_length_m = st.path_length_m;
      if (tracing) {
        traces[e].action.insert(traces[e].action.end(), {live_actions[2 * k], live_actions[2 * k + 1]});
        traces[e].reward.push_back(static_cast<float>(r.reward));
      }
      if (!st.done()) {
        still.push_back(slot);
        continue;
      }
      o.crashed = st.crashed;
      o.success = !st.crashed;
      o.crash_mesh = st.crashed ? st.crash_mesh : -1;
      o.net_displacement_m = std::hypot(st.vehicle.x - start[e][0], st.vehicle.y - start[e][1]);
      o.cells_visited = static_cast<int64_t>(st.visited_cells.size());
      if (tracing) {
        record_frame(env, slot, nullptr, fb, false, traces[e]);  // the last frame: the agent never sees it
        if (opt.on_done) opt.on_done(e, o, traces[e]);
        if (opt.traces) (*opt.traces)[e] = std::move(traces[e]);
        traces[e] = EpisodeTrace();
      } else if (opt.on_done) {
        EpisodeTrace none;
        opt.on_done(e, o, none);
      }
      if (next + fresh.size() < n) fresh.push_back(slot);  // next advances when they start
    }
    live = observe(still, fresh);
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

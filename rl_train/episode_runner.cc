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

// Rendering on or off for one run of episodes, and back to what it was afterwards, also on an exception.
class RenderingScope {
 public:
  RenderingScope(VectorEnv& env, bool on) : env_(env), previous_(env.rendering()) { env.set_rendering(on); }
  ~RenderingScope() { env_.set_rendering(previous_); }
  RenderingScope(const RenderingScope&) = delete;
  RenderingScope& operator=(const RenderingScope&) = delete;

 private:
  VectorEnv& env_;
  bool previous_;
};

}  // namespace

std::vector<EpisodeOutcome> run_episodes(VectorEnv& env, ObservationSource* source, const std::vector<uint64_t>& seeds,
                                         const EpisodeRunOptions& opt, const EnvBatchPolicy& policy) {
  const size_t n = seeds.size(), instances = static_cast<size_t>(env.size()), slots = std::min(n, instances);
  if (opt.observe && !source) throw std::logic_error("run_episodes: observing needs an observation source");
  const size_t fb = opt.observe ? source->frame_bytes() : 0, sb = fb * static_cast<size_t>(opt.stack);
  auto frames_of = [&](size_t i) {
    return opt.record_frames_when ? opt.record_frames_when(i) : i < opt.record_frames.size() && opt.record_frames[i];
  };
  const RenderingScope rendering(env, opt.observe || opt.record_frames_when ||
                                           std::any_of(opt.record_frames.begin(), opt.record_frames.end(), [](bool b) { return b; }));
  std::vector<EpisodeOutcome> out(n);
  // Per env instance: the episode it runs (index into seeds), its start, its trace and its frame stack.
  std::vector<size_t> episode_of(instances, 0);
  std::vector<std::array<double, 2>> start(instances);
  std::vector<EpisodeTrace> traces(opt.record_traces ? instances : 0);
  std::vector<uint8_t> stacks(instances * sb), frames, live_obs;
  std::vector<float> actions(instances * 2, 0.f), live_actions;
  std::vector<int> live, still, fresh;  // reused every step
  std::vector<uint64_t> fresh_seeds;
  size_t next = 0;

  // Starts the next seeds on the `fresh` instances, observes them and the continuing `still` ones in one
  // batch, and makes both the live set.
  auto observe = [&] {
    if (!fresh.empty()) {
      fresh_seeds.clear();
      for (int slot : fresh) {
        episode_of[static_cast<size_t>(slot)] = next;
        fresh_seeds.push_back(seeds[next++]);
      }
      env.reset(fresh, fresh_seeds, opt.max_steps);
    }
    live = still;
    live.insert(live.end(), fresh.begin(), fresh.end());
    frames.resize(live.size() * fb);
    if (opt.observe) source->observe(env, live, frames.data());
    for (size_t k = 0; k < live.size(); ++k) {
      const size_t slot = static_cast<size_t>(live[k]), e = episode_of[slot];
      uint8_t* st = stacks.data() + slot * sb;
      const uint8_t* frame = frames.data() + k * fb;
      if (k >= still.size()) {  // a new episode: its first frame fills the stack
        const EnvState& s = env.state(live[k]);
        out[e].seed = seeds[e];
        out[e].min_clearance_m = s.clearance_m;
        start[slot] = {s.vehicle.x, s.vehicle.y};
        for (int j = 0; j < opt.stack && fb > 0; ++j) std::memcpy(st + static_cast<size_t>(j) * fb, frame, fb);
      } else if (fb > 0) {  // (no frames, no buffers: memcpy of a null pointer is undefined even for 0 bytes)
        std::memmove(st, st + fb, sb - fb);  // oldest out, newest in
        std::memcpy(st + sb - fb, frame, fb);
      }
      if (opt.record_traces) record_frame(env, live[k], opt.observe ? frame : nullptr, fb, frames_of(e), traces[slot]);
    }
    std::sort(live.begin(), live.end());
  };

  for (size_t i = 0; i < slots; ++i) fresh.push_back(static_cast<int>(i));
  observe();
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
    still.clear();
    fresh.clear();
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
      EpisodeTrace* trace = opt.record_traces ? &traces[static_cast<size_t>(slot)] : nullptr;
      if (trace) {
        trace->action.insert(trace->action.end(), {live_actions[2 * k], live_actions[2 * k + 1]});
        trace->reward.push_back(static_cast<float>(r.reward));
      }
      if (!st.done()) {
        still.push_back(slot);
        continue;
      }
      o.crashed = st.crashed;
      o.success = !st.crashed;
      o.crash_mesh = st.crashed ? st.crash_mesh : -1;
      const auto& s0 = start[static_cast<size_t>(slot)];
      o.net_displacement_m = std::hypot(st.vehicle.x - s0[0], st.vehicle.y - s0[1]);
      o.cells_visited = static_cast<int64_t>(st.visited_cells.size());
      EpisodeTrace none;
      if (trace) record_frame(env, slot, nullptr, fb, false, *trace);  // the last frame: the agent never sees it
      if (opt.on_done) opt.on_done(e, o, trace ? *trace : none);
      if (trace) *trace = EpisodeTrace();
      if (next + fresh.size() < n) fresh.push_back(slot);  // next advances when they start
    }
    observe();
  }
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

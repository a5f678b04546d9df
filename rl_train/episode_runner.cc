#include "rl_train/episode_runner.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <future>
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

// Env instances stepped together and observed together.
struct Wave {
  std::vector<int> live, still, fresh;  // fresh: reset, not yet observed
  std::vector<float> actions;           // [env.size(), 2], env.step's layout; only this wave's rows are set
  std::vector<uint8_t> frames, live_obs;
  std::vector<float> live_actions;
  std::vector<std::pair<size_t, EpisodeTrace>> ended;  // episodes ended by the last env phase, for on_done
};

// The episodes of one run_episodes call, in two phases per wave: env_phase (physics, rendering, resets:
// env and plain data only) and think (observation source and policy, so LibTorch). With two waves one
// wave's env phase runs on another thread while the other wave thinks; they share only per-slot and
// per-episode state, each wave touching its own slots and their episodes.
class EpisodeRun {
 public:
  EpisodeRun(VectorEnv& env, ObservationSource* source, const std::vector<uint64_t>& seeds, const EpisodeRunOptions& opt,
             const EnvBatchPolicy& policy)
      : env_(env), source_(source), seeds_(seeds), opt_(opt), policy_(policy), n_(seeds.size()),
        instances_(static_cast<size_t>(env.size())), fb_(opt.observe ? source->frame_bytes() : 0),
        sb_(fb_ * static_cast<size_t>(opt.stack)), out_(n_), episode_of_(instances_, 0), start_(instances_),
        traces_(opt.record_traces ? instances_ : 0), stacks_(instances_ * sb_) {
    // Wave 1 takes the instances from ceil(N / 2) on; the first seeds go to the waves in turn, so that a
    // short run still fills both (wave 0 never gets more than its ceil(N / 2)).
    const size_t waves = static_cast<size_t>(opt.waves);
    waves_.resize(waves);
    for (Wave& wave : waves_) wave.actions.assign(instances_ * 2, 0.f);
    const size_t slots = std::min(n_, instances_);
    for (size_t k = 0; k < slots; ++k) {
      const size_t w = k % waves, lo = (instances_ * w + waves - 1) / waves;
      waves_[w].fresh.push_back(static_cast<int>(lo + k / waves));
    }
    for (Wave& wave : waves_) start_fresh(wave);
  }

  std::vector<EpisodeOutcome> run() {
    if (waves_.size() == 1) {
      Wave& wave = waves_[0];
      think(wave);
      while (!wave.live.empty() && !stopped()) {
        env_phase(wave);
        deliver(wave);
        think(wave);
      }
      return std::move(out_);
    }
    think(waves_[0]);
    for (size_t w = 0; !(waves_[0].live.empty() && waves_[1].live.empty()) && !stopped(); w ^= 1) {
      Wave &acting = waves_[w], &other = waves_[w ^ 1];
      // The acting wave's env phase beside the other wave's think (its frames rendered a phase ago).
      std::future<void> stepped = std::async(std::launch::async, [&] { env_phase(acting); });
      try {
        think(other);
      } catch (...) {
        stepped.wait();  // the phase uses this run's state: let it finish before unwinding
        throw;
      }
      stepped.get();
      deliver(acting);
    }
    return std::move(out_);
  }

 private:
  bool stopped() const { return opt_.stop && opt_.stop(); }

  bool frames_of(size_t e) const {
    return opt_.record_frames_when ? opt_.record_frames_when(e) : e < opt_.record_frames.size() && opt_.record_frames[e];
  }

  // Starts the next seeds on the wave's fresh instances (resetting renders their first frames).
  void start_fresh(Wave& wave) {
    if (wave.fresh.empty()) return;
    std::vector<uint64_t> fresh_seeds;
    for (int slot : wave.fresh) {
      episode_of_[static_cast<size_t>(slot)] = next_;
      fresh_seeds.push_back(seeds_[next_++]);
    }
    env_.reset(wave.fresh, fresh_seeds, opt_.max_steps);
  }

  // Observes the wave's continuing and fresh instances in one batch (they become its live set) and asks the
  // policy for their actions.
  void think(Wave& wave) {
    std::vector<int>& live = wave.live;
    live = wave.still;
    live.insert(live.end(), wave.fresh.begin(), wave.fresh.end());
    if (live.empty()) return;
    wave.frames.resize(live.size() * fb_);
    if (opt_.observe) source_->observe(env_, live, wave.frames.data());
    for (size_t k = 0; k < live.size(); ++k) {
      const size_t slot = static_cast<size_t>(live[k]), e = episode_of_[slot];
      uint8_t* st = stacks_.data() + slot * sb_;
      const uint8_t* frame = wave.frames.data() + k * fb_;
      if (k >= wave.still.size()) {  // a new episode: its first frame fills the stack
        const EnvState& s = env_.state(live[k]);
        out_[e].seed = seeds_[e];
        out_[e].min_clearance_m = s.clearance_m;
        start_[slot] = {s.vehicle.x, s.vehicle.y};
        for (int j = 0; j < opt_.stack && fb_ > 0; ++j) std::memcpy(st + static_cast<size_t>(j) * fb_, frame, fb_);
      } else if (fb_ > 0) {  // (no frames, no buffers: memcpy of a null pointer is undefined even for 0 bytes)
        std::memmove(st, st + fb_, sb_ - fb_);  // oldest out, newest in
        std::memcpy(st + sb_ - fb_, frame, fb_);
      }
      if (opt_.record_traces) record_frame(env_, live[k], opt_.observe ? frame : nullptr, fb_, frames_of(e), traces_[slot]);
    }
    std::sort(live.begin(), live.end());
    wave.live_obs.resize(live.size() * sb_);
    for (size_t k = 0; k < live.size() && sb_ > 0; ++k) {
      std::memcpy(wave.live_obs.data() + k * sb_, stacks_.data() + static_cast<size_t>(live[k]) * sb_, sb_);
    }
    wave.live_actions.resize(live.size() * 2);
    policy_(opt_.observe ? wave.live_obs.data() : nullptr, live, wave.live_actions.data());
    for (size_t k = 0; k < live.size(); ++k) {
      wave.actions[2 * static_cast<size_t>(live[k])] = wave.live_actions[2 * k];
      wave.actions[2 * static_cast<size_t>(live[k]) + 1] = wave.live_actions[2 * k + 1];
    }
  }

  // Steps the wave's live instances with its actions, books the step, sets ended episodes aside for
  // deliver() and starts the next seeds on their instances.
  void env_phase(Wave& wave) {
    if (wave.live.empty()) return;
    env_.step(wave.actions, wave.live);
    wave.still.clear();
    wave.fresh.clear();
    for (size_t k = 0; k < wave.live.size(); ++k) {
      const int slot = wave.live[k];
      const size_t e = episode_of_[static_cast<size_t>(slot)];
      const EnvState& st = env_.state(slot);
      const StepResult& r = env_.last_step(slot);
      EpisodeOutcome& o = out_[e];
      o.episode_return += r.reward;
      o.steps += 1;
      o.min_clearance_m = std::min(o.min_clearance_m, r.clearance_m);
      o.path_length_m = st.path_length_m;
      EpisodeTrace* trace = opt_.record_traces ? &traces_[static_cast<size_t>(slot)] : nullptr;
      if (trace) {
        trace->action.insert(trace->action.end(), {wave.live_actions[2 * k], wave.live_actions[2 * k + 1]});
        trace->reward.push_back(static_cast<float>(r.reward));
      }
      if (!st.done()) {
        wave.still.push_back(slot);
        continue;
      }
      o.crashed = st.crashed;
      o.success = !st.crashed;
      o.crash_mesh = st.crashed ? st.crash_mesh : -1;
      const auto& s0 = start_[static_cast<size_t>(slot)];
      o.net_displacement_m = std::hypot(st.vehicle.x - s0[0], st.vehicle.y - s0[1]);
      o.cells_visited = static_cast<int64_t>(st.visited_cells.size());
      if (trace) record_frame(env_, slot, nullptr, fb_, false, *trace);  // the last frame: the agent never sees it
      wave.ended.emplace_back(e, trace ? std::move(*trace) : EpisodeTrace());
      if (trace) *trace = EpisodeTrace();
      if (next_ + wave.fresh.size() < n_) wave.fresh.push_back(slot);  // next_ advances when they start
    }
    start_fresh(wave);
  }

  // on_done for the episodes the wave's last env phase ended, in the order they ended, on the caller's thread.
  void deliver(Wave& wave) {
    for (auto& [e, trace] : wave.ended) {
      if (opt_.on_done) opt_.on_done(e, out_[e], trace);
    }
    wave.ended.clear();
  }

  VectorEnv& env_;
  ObservationSource* source_;
  const std::vector<uint64_t>& seeds_;
  const EpisodeRunOptions& opt_;
  const EnvBatchPolicy& policy_;
  const size_t n_, instances_, fb_, sb_;
  std::vector<EpisodeOutcome> out_;
  // Per env instance: the episode it runs (index into seeds), its start, its trace and its frame stack.
  std::vector<size_t> episode_of_;
  std::vector<std::array<double, 2>> start_;
  std::vector<EpisodeTrace> traces_;
  std::vector<uint8_t> stacks_;
  std::vector<Wave> waves_;
  size_t next_ = 0;  // the next seed to start (env phases and the constructor only)
};

}  // namespace

std::vector<EpisodeOutcome> run_episodes(VectorEnv& env, ObservationSource* source, const std::vector<uint64_t>& seeds,
                                         const EpisodeRunOptions& opt, const EnvBatchPolicy& policy) {
  if (opt.observe && !source) throw std::logic_error("run_episodes: observing needs an observation source");
  if (opt.waves != 1 && opt.waves != 2) throw std::logic_error("run_episodes: waves must be 1 or 2");
  if (env.size() < opt.waves) throw std::logic_error("run_episodes: fewer env instances than waves");
  const RenderingScope rendering(env, opt.observe || opt.record_frames_when ||
                                           std::any_of(opt.record_frames.begin(), opt.record_frames.end(), [](bool b) { return b; }));
  return EpisodeRun(env, source, seeds, opt, policy).run();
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

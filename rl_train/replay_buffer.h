// The replay memory of Algorithm 1: every frame stored once as uint8 (C x S x S), observations rebuilt as
// stacks of the last `stack` frames by index. An episode's first frame fills the slots before it (the
// reference's reset), and a stack never reaches into the previous episode. Transitions are sampled either
// proportionally to priority (PER: float64 sum tree, stratified, alpha, beta annealed, IS weights divided by
// the batch maximum) or uniformly (the same tree with priority 1 for every valid transition).
//
// Slots are numbered in write order (absolute index n, ring position n % capacity). Slot j (not an episode
// start) is the transition: obs = stack ending at j - 1, action/reward/terminal stored at j, next_obs =
// stack ending at j. A transition stays valid while every frame its obs stack needs is still in the ring.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "core/rng.h"
#include "rl_train/sum_tree.h"

namespace dcuprl {

struct ReplayOptions {
  int64_t capacity = 100000;  // frames (= transitions + episode starts)
  int frame_channels = 1;     // 1: depth, 3: RGB
  int frame_size = 100;       // S
  int stack = 3;
  bool prioritized = true;
  double alpha = 0.6, beta_start = 0.4, beta_end = 1.0, epsilon = 1e-5;
  int64_t beta_samplings = 100000;  // sample() calls over which beta goes linearly from start to end
  // n-step returns (DrQ-v2): a sampled transition's reward is the discounted sum of up to n_step rewards of
  // its episode, its next_obs the stack after the last of them. 1: the one-step transition (Algorithm 1).
  int n_step = 1;
  double discount = 0.99;  // per stored transition (decision), for the n-step sum
};

struct ReplayBatch {
  int64_t size = 0;
  std::vector<uint8_t> obs, next_obs;  // [B, stack * C, S, S]
  std::vector<float> action;           // [B, 2]
  // reward: the (n-step) return; not_done: the weight of the bootstrap beside the agent's discount, 0 after
  // a crash, else discount^(m-1) for m summed rewards (1 for one step, so one-step batches are unchanged).
  std::vector<float> reward, not_done, weight;
  std::vector<int64_t> slot;           // ring positions, for update_priorities
};

class ReplayBuffer {
 public:
  explicit ReplayBuffer(const ReplayOptions& options);

  // Memory the buffer allocates for these options (frames, per-slot fields, the tree).
  static size_t bytes_for(const ReplayOptions& options);
  size_t allocated_bytes() const;

  const ReplayOptions& options() const { return opt_; }
  size_t frame_bytes() const { return frame_bytes_; }
  size_t stack_bytes() const { return frame_bytes_ * static_cast<size_t>(opt_.stack); }
  int64_t written() const { return written_; }      // slots ever written
  int64_t transitions() const { return valid_; }   // currently sampleable
  int64_t samplings() const { return samplings_; }
  double beta() const;
  double max_priority() const { return max_priority_; }

  void start_episode(const uint8_t* frame);
  // The frame observed after `action`; terminal = a crash (time-limit ends are not terminal).
  void add_step(const float action[2], float reward, bool terminal, const uint8_t* next_frame);
  // The stack ending at absolute slot k (oldest frame first) into out (stack_bytes()).
  void stack_at(int64_t k, uint8_t* out) const;
  // The current observation: the stack ending at the last written slot.
  void latest_stack(uint8_t* out) const { stack_at(written_ - 1, out); }

  ReplayBatch sample(int64_t batch, Rng& rng);
  // priority = mean |TD error| of the twin critics + epsilon (no-op for uniform replay).
  void update_priorities(const std::vector<int64_t>& slots, const std::vector<double>& mean_abs_td);

  // HDF5 group with every slot, priority and counter; load() checks the options match.
  void save(const std::string& path) const;
  void load(const std::string& path);

 private:
  struct NStep {
    int64_t last = 0;   // absolute slot whose stack is next_obs
    double reward = 0;  // sum over m slots of discount^j r_j
    double bootstrap = 1;  // discount^(m-1)
    bool terminal = false;
  };
  NStep n_step_from(int64_t k) const;  // from the transition at absolute slot k
  int64_t pos(int64_t k) const { return k % opt_.capacity; }
  int64_t oldest() const { return written_ > opt_.capacity ? written_ - opt_.capacity : 0; }
  bool is_valid(int64_t k) const;
  void set_valid(int64_t k, bool valid, double priority);
  void write_slot(const uint8_t* frame);

  ReplayOptions opt_;
  size_t frame_bytes_;
  std::vector<uint8_t> frames_;
  std::vector<float> action_, reward_;
  std::vector<uint8_t> terminal_, first_;
  std::vector<int64_t> episode_start_;  // absolute slot of the episode's first frame
  SumTree tree_;
  int64_t written_ = 0, valid_ = 0, samplings_ = 0;
  double max_priority_ = 1.0;
};

}  // namespace dcuprl

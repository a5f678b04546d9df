#include "rl_train/replay_buffer.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "core/error.h"
#include "core/h5.h"

namespace dcuprl {

ReplayBuffer::ReplayBuffer(const ReplayOptions& o)
    : opt_(o),
      frame_bytes_(static_cast<size_t>(o.frame_channels) * static_cast<size_t>(o.frame_size) * static_cast<size_t>(o.frame_size)),
      tree_(o.capacity) {
  if (o.capacity < 2 * o.stack) throw InputError("replay capacity must be at least twice the frame stack");
  if (o.alpha < 0 || o.epsilon <= 0 || o.beta_samplings < 1) throw InputError("replay: alpha >= 0, epsilon > 0, beta_samplings >= 1");
  const size_t c = static_cast<size_t>(o.capacity);
  frames_.assign(c * frame_bytes_, 0);
  action_.assign(2 * c, 0.f);
  reward_.assign(c, 0.f);
  terminal_.assign(c, 0);
  first_.assign(c, 0);
  episode_start_.assign(c, 0);
}

size_t ReplayBuffer::bytes_for(const ReplayOptions& o) {
  const size_t c = static_cast<size_t>(o.capacity);
  const size_t frame = static_cast<size_t>(o.frame_channels) * static_cast<size_t>(o.frame_size) * static_cast<size_t>(o.frame_size);
  const size_t per_slot = frame + 2 * sizeof(float) + sizeof(float) + 2 * sizeof(uint8_t) + sizeof(int64_t);
  return c * per_slot + SumTree::bytes_for(o.capacity);
}

size_t ReplayBuffer::allocated_bytes() const {
  return frames_.size() + (action_.size() + reward_.size()) * sizeof(float) + terminal_.size() + first_.size() +
         episode_start_.size() * sizeof(int64_t) + tree_.allocated_bytes();
}

double ReplayBuffer::beta() const {
  const double f = std::min(1.0, static_cast<double>(samplings_) / static_cast<double>(opt_.beta_samplings));
  return opt_.beta_start + f * (opt_.beta_end - opt_.beta_start);
}

bool ReplayBuffer::is_valid(int64_t k) const {
  if (k < oldest() || k >= written_ || first_[static_cast<size_t>(pos(k))]) return false;
  const int64_t needed = std::max(k - opt_.stack, episode_start_[static_cast<size_t>(pos(k))]);
  return needed >= oldest();
}

void ReplayBuffer::set_valid(int64_t k, bool valid, double priority) {
  const bool was = tree_.get(pos(k)) > 0;
  tree_.set(pos(k), valid ? priority : 0.0);
  valid_ += static_cast<int64_t>(valid) - static_cast<int64_t>(was);
}

void ReplayBuffer::write_slot(const uint8_t* frame) {
  const int64_t k = written_;
  if (tree_.get(pos(k)) > 0) set_valid(k, false, 0);  // the slot being overwritten
  std::memcpy(frames_.data() + static_cast<size_t>(pos(k)) * frame_bytes_, frame, frame_bytes_);
  ++written_;
  // Transitions whose stacks reached into the slot just overwritten are no longer sampleable.
  for (int64_t j = oldest(); j < std::min(oldest() + opt_.stack + 1, k); ++j) {
    if (tree_.get(pos(j)) > 0 && !is_valid(j)) set_valid(j, false, 0);
  }
}

void ReplayBuffer::start_episode(const uint8_t* frame) {
  const int64_t k = written_;
  const size_t p = static_cast<size_t>(pos(k));
  first_[p] = 1;
  episode_start_[p] = k;
  terminal_[p] = 0;
  reward_[p] = 0.f;
  action_[2 * p] = action_[2 * p + 1] = 0.f;
  write_slot(frame);
}

void ReplayBuffer::add_step(const float action[2], float reward, bool terminal, const uint8_t* next_frame) {
  if (written_ == 0 || terminal_[static_cast<size_t>(pos(written_ - 1))]) {
    throw std::logic_error("ReplayBuffer::add_step without an open episode (call start_episode first)");
  }
  const int64_t k = written_;
  const size_t p = static_cast<size_t>(pos(k));
  episode_start_[p] = episode_start_[static_cast<size_t>(pos(k - 1))];
  first_[p] = 0;
  terminal_[p] = terminal ? 1 : 0;
  reward_[p] = reward;
  action_[2 * p] = action[0];
  action_[2 * p + 1] = action[1];
  write_slot(next_frame);
  if (is_valid(k)) set_valid(k, true, opt_.prioritized ? std::pow(max_priority_, opt_.alpha) : 1.0);
}

void ReplayBuffer::stack_at(int64_t k, uint8_t* out) const {
  const int64_t start = episode_start_[static_cast<size_t>(pos(k))];
  for (int s = 0; s < opt_.stack; ++s) {
    const int64_t j = std::max(k - (opt_.stack - 1) + s, start);
    std::memcpy(out + static_cast<size_t>(s) * frame_bytes_, frames_.data() + static_cast<size_t>(pos(j)) * frame_bytes_,
                frame_bytes_);
  }
}

ReplayBuffer::NStep ReplayBuffer::n_step_from(int64_t k) const {
  NStep n;
  n.last = k;
  n.reward = reward_[static_cast<size_t>(pos(k))];
  n.terminal = terminal_[static_cast<size_t>(pos(k))] != 0;
  double weight = 1;
  // Later slots of the same episode, while written: an episode's end (a crash, or the time limit before
  // the next episode's first slot) and the newest slot end the sum early.
  for (int m = 1; m < opt_.n_step && !n.terminal; ++m) {
    const int64_t next = n.last + 1;
    if (next >= written_ || first_[static_cast<size_t>(pos(next))]) break;
    weight *= opt_.discount;
    n.reward += weight * reward_[static_cast<size_t>(pos(next))];
    n.terminal = terminal_[static_cast<size_t>(pos(next))] != 0;
    n.last = next;
  }
  n.bootstrap = weight;
  return n;
}

ReplayBatch ReplayBuffer::sample(int64_t batch, Rng& rng) {
  if (valid_ < 1) throw std::logic_error("ReplayBuffer::sample on an empty buffer");
  ReplayBatch b;
  b.size = batch;
  const size_t B = static_cast<size_t>(batch);
  b.obs.resize(B * stack_bytes());
  b.next_obs.resize(B * stack_bytes());
  b.action.resize(2 * B);
  b.reward.resize(B);
  b.not_done.resize(B);
  b.weight.assign(B, 1.f);
  b.slot.resize(B);
  const double total = tree_.total(), segment = total / static_cast<double>(batch), beta_now = beta();
  std::vector<double> w(B);
  for (size_t i = 0; i < B; ++i) {
    const int64_t p = tree_.find((static_cast<double>(i) + rng.uniform()) * segment);  // stratified
    const int64_t k = p + opt_.capacity * ((written_ - 1 - p) / opt_.capacity);         // absolute slot at p
    b.slot[i] = p;
    stack_at(k - 1, b.obs.data() + i * stack_bytes());
    const size_t q = static_cast<size_t>(p);
    b.action[2 * i] = action_[2 * q];
    b.action[2 * i + 1] = action_[2 * q + 1];
    if (opt_.n_step == 1) {
      stack_at(k, b.next_obs.data() + i * stack_bytes());
      b.reward[i] = reward_[q];
      b.not_done[i] = terminal_[q] ? 0.f : 1.f;
    } else {
      const NStep n = n_step_from(k);
      stack_at(n.last, b.next_obs.data() + i * stack_bytes());
      b.reward[i] = static_cast<float>(n.reward);
      b.not_done[i] = n.terminal ? 0.f : static_cast<float>(n.bootstrap);
    }
    w[i] = std::pow(static_cast<double>(valid_) * tree_.get(p) / total, -beta_now);
  }
  if (opt_.prioritized) {
    const double w_max = *std::max_element(w.begin(), w.end());
    for (size_t i = 0; i < B; ++i) b.weight[i] = static_cast<float>(w[i] / w_max);
  }
  ++samplings_;
  return b;
}

void ReplayBuffer::update_priorities(const std::vector<int64_t>& slots, const std::vector<double>& mean_abs_td) {
  if (!opt_.prioritized) return;
  for (size_t i = 0; i < slots.size(); ++i) {
    if (!std::isfinite(mean_abs_td[i])) throw RunError("non-finite TD error for a replay priority");
    const double p = mean_abs_td[i] + opt_.epsilon;
    max_priority_ = std::max(max_priority_, p);
    if (tree_.get(slots[i]) > 0) tree_.set(slots[i], std::pow(p, opt_.alpha));
  }
}

void ReplayBuffer::save(const std::string& path) const {
  h5::File file = h5::File::create(path);
  const hid_t g = file.id();
  h5::write_attr(g, "format", std::string("dcuprl.replay"));
  h5::write_attr(g, "version", int64_t{1});
  h5::write_attr(g, "capacity", opt_.capacity);
  h5::write_attr(g, "frame_channels", int64_t{opt_.frame_channels});
  h5::write_attr(g, "frame_size", int64_t{opt_.frame_size});
  h5::write_attr(g, "prioritized", int64_t{opt_.prioritized});
  h5::write_attr(g, "written", written_);
  h5::write_attr(g, "samplings", samplings_);
  h5::write_attr(g, "max_priority", max_priority_);
  const hsize_t used = static_cast<hsize_t>(std::min(written_, opt_.capacity)), fb = frame_bytes_;
  h5::WriteOptions frames_opt;
  frames_opt.chunk = {std::min<hsize_t>(used, 256), fb};
  frames_opt.deflate_level = 1;
  if (used > 0) {
    h5::write_dataset(g, "frames", frames_.data(), {used, fb}, frames_opt, path);
    h5::write_dataset(g, "action", action_.data(), {used, 2}, {}, path);
    h5::write_dataset(g, "reward", reward_.data(), {used}, {}, path);
    h5::write_dataset(g, "terminal", terminal_.data(), {used}, {}, path);
    h5::write_dataset(g, "first", first_.data(), {used}, {}, path);
    h5::write_dataset(g, "episode_start", episode_start_.data(), {used}, {}, path);
    std::vector<double> leaves(used);
    for (hsize_t i = 0; i < used; ++i) leaves[i] = tree_.get(static_cast<int64_t>(i));
    h5::write_dataset(g, "priority", leaves.data(), {used}, {}, path);
  }
  file.close();
}

void ReplayBuffer::load(const std::string& path) {
  h5::File file = h5::File::open_read(path);
  const hid_t g = file.id();
  if (h5::read_attr_string(g, "format", path) != "dcuprl.replay" || h5::read_attr_int(g, "version", path) != 1) {
    throw InputError(path + ": format: expected dcuprl.replay version 1");
  }
  auto check = [&](const char* name, int64_t expected) {
    const int64_t found = h5::read_attr_int(g, name, path);
    if (found != expected) {
      throw InputError(path + ": " + name + " is " + std::to_string(found) + ", the config gives " + std::to_string(expected));
    }
  };
  check("capacity", opt_.capacity);
  check("frame_channels", opt_.frame_channels);
  check("frame_size", opt_.frame_size);
  check("prioritized", opt_.prioritized);
  written_ = h5::read_attr_int(g, "written", path);
  samplings_ = h5::read_attr_int(g, "samplings", path);
  max_priority_ = h5::read_attr_double(g, "max_priority", path);
  const size_t used = static_cast<size_t>(std::min(written_, opt_.capacity));
  tree_ = SumTree(opt_.capacity);
  valid_ = 0;
  if (used == 0) return;
  auto read_into = [&](const char* name, auto& dst, size_t per_slot) {
    using T = typename std::decay_t<decltype(dst)>::value_type;
    std::vector<hsize_t> dims;
    const std::vector<T> v = h5::read_dataset<T>(g, name, &dims, path);
    if (v.size() != used * per_slot) throw InputError(path + ": " + name + ": wrong size (truncated file?)");
    std::copy(v.begin(), v.end(), dst.begin());
  };
  read_into("frames", frames_, frame_bytes_);
  read_into("action", action_, 2);
  read_into("reward", reward_, 1);
  read_into("terminal", terminal_, 1);
  read_into("first", first_, 1);
  read_into("episode_start", episode_start_, 1);
  std::vector<double> leaves(used);
  read_into("priority", leaves, 1);
  for (size_t i = 0; i < used; ++i) {
    tree_.set(static_cast<int64_t>(i), leaves[i]);
    valid_ += leaves[i] > 0;
  }
}

}  // namespace dcuprl

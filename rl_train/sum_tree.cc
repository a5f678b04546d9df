#include "rl_train/sum_tree.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace dcuprl {

SumTree::SumTree(int64_t capacity) : capacity_(capacity), leaves_(1) {
  if (capacity < 1) throw std::invalid_argument("SumTree capacity must be >= 1");
  while (leaves_ < capacity) leaves_ *= 2;
  nodes_.assign(static_cast<size_t>(2 * leaves_), 0.0);
}

size_t SumTree::bytes_for(int64_t capacity) {
  int64_t leaves = 1;
  while (leaves < capacity) leaves *= 2;
  return static_cast<size_t>(2 * leaves) * sizeof(double);
}

void SumTree::set(int64_t index, double priority) {
  if (index < 0 || index >= capacity_) throw std::out_of_range("SumTree index " + std::to_string(index));
  if (!(priority >= 0) || !std::isfinite(priority)) throw std::invalid_argument("SumTree priority must be finite and >= 0");
  size_t k = static_cast<size_t>(leaves_ + index);
  nodes_[k] = priority;
  // Recompute parents from their children (no incremental deltas), so float error cannot accumulate.
  for (k /= 2; k >= 1; k /= 2) nodes_[k] = nodes_[2 * k] + nodes_[2 * k + 1];
}

int64_t SumTree::find(double mass) const {
  if (!(total() > 0)) throw std::logic_error("SumTree::find on an empty tree");
  size_t k = 1;
  while (k < static_cast<size_t>(leaves_)) {
    const size_t left = 2 * k;
    // Go left when the mass is inside the left subtree, or when the right one is empty (rounding at the end).
    if (mass < nodes_[left] || nodes_[left + 1] <= 0) {
      k = left;
    } else {
      mass -= nodes_[left];
      k = left + 1;
    }
  }
  return static_cast<int64_t>(k) - leaves_;
}

}  // namespace dcuprl

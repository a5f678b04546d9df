// Proportional prioritized replay's sum tree (Schaul et al. 2016): float64 sums over any capacity (the leaf
// layer is padded to a power of two with zero leaves), prefix search bounded to real leaves, so the last
// leaf is reachable and rounding can never return a padding leaf or a zero-priority one.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

namespace dcuprl {

class SumTree {
 public:
  explicit SumTree(int64_t capacity);

  int64_t capacity() const { return capacity_; }
  static size_t bytes_for(int64_t capacity);
  size_t allocated_bytes() const { return nodes_.size() * sizeof(double); }
  void set(int64_t index, double priority);  // priority >= 0 (already raised to alpha)
  double get(int64_t index) const { return nodes_[static_cast<size_t>(leaves_ + index)]; }
  double total() const { return nodes_[1]; }
  // The leaf whose cumulative range [sum before, sum before + p) holds `mass`, for mass in [0, total()).
  // Leaves of priority 0 are never returned (a mass at or past the end maps to the last positive leaf).
  int64_t find(double mass) const;

 private:
  int64_t capacity_, leaves_;
  std::vector<double> nodes_;  // 1-based heap: node k has children 2k, 2k+1; leaves at [leaves_, 2 leaves_)
};

}  // namespace dcuprl

// The sum tree against brute force: totals, prefix search, the last leaf, sampling frequencies.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "core/rng.h"
#include "rl_train/sum_tree.h"

using namespace dcuprl;

namespace {
// The leaf a brute-force cumulative scan gives for `mass`.
int64_t scan(const std::vector<double>& p, double mass) {
  double c = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    c += p[i];
    if (mass < c) return static_cast<int64_t>(i);
  }
  return -1;
}
}  // namespace

class SumTreeCapacity : public ::testing::TestWithParam<int64_t> {};

TEST_P(SumTreeCapacity, TotalAndPrefixSearchMatchBruteForce) {
  const int64_t n = GetParam();
  SumTree tree(n);
  std::vector<double> p(static_cast<size_t>(n));
  Rng rng(3);
  for (int64_t i = 0; i < n; ++i) {
    p[static_cast<size_t>(i)] = (i % 3 == 1) ? 0.0 : rng.uniform(0.1, 2.0);  // some zero leaves
    tree.set(i, p[static_cast<size_t>(i)]);
  }
  const double total = std::accumulate(p.begin(), p.end(), 0.0);
  EXPECT_NEAR(tree.total(), total, 1e-12);
  for (int k = 0; k < 2000; ++k) {
    const double mass = rng.uniform() * total;
    const int64_t expected = scan(p, mass);
    const int64_t found = tree.find(mass);
    EXPECT_EQ(found, expected) << "mass " << mass;
    EXPECT_GT(p[static_cast<size_t>(found)], 0.0);
  }
  // The very end of the range (rounding) maps to the last positive leaf, never to padding.
  int64_t last_positive = n - 1;
  while (p[static_cast<size_t>(last_positive)] == 0) --last_positive;
  EXPECT_EQ(tree.find(total), last_positive);
  EXPECT_EQ(tree.find(total * (1 + 1e-12)), last_positive);
}

INSTANTIATE_TEST_SUITE_P(PowersAndNot, SumTreeCapacity, ::testing::Values(1, 2, 5, 8, 13, 64, 1000));

TEST(SumTree, LastLeafIsSampledAndFrequenciesFollowPriorities) {
  // Capacity 7 (not a power of two), priorities 1..7; 140,000 stratified-free draws with a fixed seed.
  SumTree tree(7);
  for (int i = 0; i < 7; ++i) tree.set(i, i + 1.0);
  ASSERT_DOUBLE_EQ(tree.total(), 28.0);
  std::vector<int> hits(7, 0);
  Rng rng(11);
  const int draws = 140000;
  for (int k = 0; k < draws; ++k) ++hits[static_cast<size_t>(tree.find(rng.uniform() * tree.total()))];
  for (int i = 0; i < 7; ++i) {
    const double expected = (i + 1.0) / 28.0;
    const double sd = std::sqrt(expected * (1 - expected) / draws);
    // 5 standard deviations: a failure here is a bug, not bad luck (p < 1e-6 per leaf).
    EXPECT_NEAR(hits[static_cast<size_t>(i)] / static_cast<double>(draws), expected, 5 * sd) << "leaf " << i;
  }
  EXPECT_GT(hits[6], 0);
}

TEST(SumTree, UpdatesOverwriteNotAccumulate) {
  SumTree tree(5);
  for (int round = 0; round < 1000; ++round) {  // many rewrites of the same leaves, as after wrap-around
    for (int i = 0; i < 5; ++i) tree.set(i, 0.1 * ((round + i) % 7) + 0.01);
  }
  double sum = 0;
  for (int i = 0; i < 5; ++i) sum += tree.get(i);
  EXPECT_DOUBLE_EQ(tree.total(), sum);
  tree.set(2, 0.0);
  for (int k = 0; k < 100; ++k) EXPECT_NE(tree.find(tree.total() * k / 100.0), 2);
  EXPECT_THROW(tree.set(5, 1.0), std::out_of_range);
  EXPECT_THROW(tree.set(0, -1.0), std::invalid_argument);
}

#include "core/rng.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

using namespace dcuprl;

TEST(Rng, SameSeedSameStreamDifferentSeedsDiffer) {
  Rng a(42), b(42), c(43);
  for (int i = 0; i < 100; ++i) {
    uint64_t x = a.next_u64();
    EXPECT_EQ(x, b.next_u64());
    EXPECT_NE(x, c.next_u64());
  }
}

TEST(Rng, DerivedSeedsDependOnEveryPart) {
  std::set<uint64_t> seeds;
  for (uint64_t run : {0u, 1u})
    for (const char* purpose : {"spawn", "actuation", "flight"})
      for (uint64_t i = 0; i < 50; ++i) seeds.insert(derive_seed(run, purpose, i));
  EXPECT_EQ(seeds.size(), 2u * 3u * 50u);
  EXPECT_EQ(derive_seed(7, "spawn", 3), derive_seed(7, "spawn", 3));
}

TEST(Rng, UniformAndNormalHaveTheirMoments) {
  Rng rng(1);
  const int n = 200000;
  double su = 0, sn = 0, sn2 = 0;
  for (int i = 0; i < n; ++i) {
    double u = rng.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    su += u;
    double z = rng.normal();
    sn += z;
    sn2 += z * z;
  }
  EXPECT_NEAR(su / n, 0.5, 0.005);
  EXPECT_NEAR(sn / n, 0.0, 0.01);
  EXPECT_NEAR(sn2 / n, 1.0, 0.01);
}

TEST(Rng, StateRoundTrips) {
  Rng a(5);
  a.normal();  // leaves a spare normal cached
  Rng b;
  b.set_state(a.state());
  for (int i = 0; i < 10; ++i) EXPECT_EQ(a.normal(), b.normal());
}

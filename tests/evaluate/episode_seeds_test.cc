// The episodes that choose an agent's checkpoint (rl_train's validation seeds) are never the episodes that
// test it (evaluate's): a choice made on the test episodes would flatter the result it reports.
#include <gtest/gtest.h>

#include <set>

#include "evaluate/evaluator.h"
#include "rl_train/rl_trainer.h"

using namespace dcuprl;

TEST(EpisodeSeeds, ValidationSeedsNeverMeetTestSeeds) {
  std::set<uint64_t> test;
  for (uint64_t eval_seed : {1, 2, 3, 7}) {
    for (int64_t k = 0; k < 1000; ++k) test.insert(evaluation_episode_seed(eval_seed, k));
  }
  ASSERT_EQ(test.size(), 4000u);
  std::set<uint64_t> validation;
  for (uint64_t training_seed = 1; training_seed <= 10; ++training_seed) {
    for (uint64_t s : validation_episode_seeds(training_seed, 100)) {
      EXPECT_EQ(test.count(s), 0u) << "training seed " << training_seed;
      validation.insert(s);
    }
  }
  EXPECT_EQ(validation.size(), 1000u);  // and no two seeds' validation episodes coincide either
}

TEST(EpisodeSeeds, ValidationSeedsAreTheTrainingSeedsOwn) {
  const auto a = validation_episode_seeds(3, 20), b = validation_episode_seeds(3, 10);
  ASSERT_EQ(a.size(), 20u);
  EXPECT_EQ(std::vector<uint64_t>(a.begin(), a.begin() + 10), b);  // more episodes extend the set
  EXPECT_NE(validation_episode_seeds(4, 10), b);
}

// Which periodic evaluation best/ keeps (rl.best_by), and its key's validation.
#include <gtest/gtest.h>

#include <limits>

#include "../input_error.h"
#include "core/config.h"
#include "rl_train/rl_trainer.h"

using namespace dcuprl;

namespace {

EvalPoint point(int moving_successes, double mean_return) {
  EvalPoint p;
  p.moving_successes = moving_successes;
  p.mean_return = mean_return;
  return p;
}

const EvalPoint kNone = point(-1, -std::numeric_limits<double>::infinity());

}  // namespace

TEST(CheckpointSelection, MovingSuccessRanksBeforeReturn) {
  // 7 moving successes at a lower return beat 6 at a higher one; the return only breaks ties.
  EXPECT_TRUE(better_evaluation(BestBy::moving_success, point(7, -2.0), point(6, 1.0)));
  EXPECT_FALSE(better_evaluation(BestBy::moving_success, point(6, 1.0), point(7, -2.0)));
  EXPECT_TRUE(better_evaluation(BestBy::moving_success, point(7, 0.5), point(7, 0.4)));
  EXPECT_FALSE(better_evaluation(BestBy::moving_success, point(7, 0.4), point(7, 0.4)));  // a tie keeps the earlier
  EXPECT_TRUE(better_evaluation(BestBy::moving_success, point(0, -9.0), kNone));  // the first evaluation is kept
}

TEST(CheckpointSelection, MeanReturnIgnoresMovingSuccess) {
  EXPECT_FALSE(better_evaluation(BestBy::mean_return, point(7, -2.0), point(6, 1.0)));
  EXPECT_TRUE(better_evaluation(BestBy::mean_return, point(0, 1.5), point(10, 1.0)));
  EXPECT_FALSE(better_evaluation(BestBy::mean_return, point(10, 1.0), point(0, 1.0)));
  EXPECT_TRUE(better_evaluation(BestBy::mean_return, point(0, -9.0), kNone));
}

TEST(CheckpointSelection, KeyIsReadAndCheckedByName) {
  EXPECT_EQ(read_rl_settings(Config::from_text("rl: {}\n", "q.yaml"), "depth_cuprl").best_by, BestBy::mean_return);
  EXPECT_EQ(read_rl_settings(Config::from_text("rl: {best_by: moving_success}\n", "q.yaml"), "depth_cuprl").best_by,
            BestBy::moving_success);
  const std::string msg = dcuprl::testing::input_error_of(
      [] { read_rl_settings(Config::from_text("rl: {best_by: succes}\n", "q.yaml"), "depth_cuprl"); });
  EXPECT_NE(msg.find("q.yaml"), std::string::npos) << msg;
  EXPECT_NE(msg.find("rl.best_by"), std::string::npos) << msg;
  EXPECT_NE(msg.find("succes"), std::string::npos) << msg;
}

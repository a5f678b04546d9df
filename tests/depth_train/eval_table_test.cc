// depth_train eval's table read back: format_eval_table's text gives the same rows and its closing lines,
// and text that is not such a table is named with its line.
#include <gtest/gtest.h>

#include "../input_error.h"
#include "depth_train/eval_table.h"
#include "depth_train/evaluation.h"

using namespace dcuprl;

TEST(EvalTable, WhatFormatEvalTableWroteReadsBack) {
  EvalSummary s;
  EvalRow model{"model", "all_valid", "metric", {}};
  model.errors = {0.0982, 0.0638, 0.3244, 0.1293, 0.946, 0.980, 0.991, 800};
  EvalRow constant{"constant", "gt_le_5m", "median", {}};
  constant.errors = {0.3854, 0.5267, 0.8744, 0.4266, 0.530, 0.725, 0.823, 800};
  s.rows = {model, constant};
  s.frames = 800, s.observation_mae = 8.51, s.log_spread_prediction = 0.4609, s.log_spread_ground_truth = 0.4409;
  const EvalTable t = parse_eval_table(format_eval_table(s), "eval.txt");
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(t.rows[1].predictor, "constant");
  EXPECT_EQ(t.rows[1].split, "gt_le_5m");
  EXPECT_EQ(t.rows[1].scaling, "median");
  EXPECT_DOUBLE_EQ(t.rows[0].errors.abs_rel, 0.0982);
  EXPECT_DOUBLE_EQ(t.rows[0].errors.a3, 0.991);
  EXPECT_DOUBLE_EQ(t.rows[1].errors.rmse_log, 0.4266);
  ASSERT_EQ(t.notes.size(), 2u);
  EXPECT_EQ(t.notes[0], "800 frames; agent observation (100 x 100 uint8, metric scale) mean abs error 8.51");
  EXPECT_NE(t.notes[1].find("ratio 1.05"), std::string::npos) << t.notes[1];
}

namespace {

// The message names the file, the line and what was expected there.
void expect_named(const std::string& text, const std::vector<std::string>& parts) {
  const std::string message = dcuprl::testing::input_error_of([&] { parse_eval_table(text, "runs/depth/eval.txt"); });
  for (const std::string& part : parts) EXPECT_NE(message.find(part), std::string::npos) << message;
}

}  // namespace

TEST(EvalTable, OtherTextIsNamedWithItsLine) {
  expect_named("AbsRel 0.1\n", {"runs/depth/eval.txt", "line 1", "header"});
  expect_named("predictor pixels scaling AbsRel\nmodel all_valid metric 0.1 0.2\n", {"runs/depth/eval.txt", "line 2", "metric row"});
  expect_named("predictor pixels\n", {"runs/depth/eval.txt", "no metric rows"});
}

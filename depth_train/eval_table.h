// depth_train eval's table (eval.txt, written by format_eval_table in evaluation.h) read back, so that a
// kept result part's depth metrics reach a report without the registry. No LibTorch here.
#pragma once
#include <string>
#include <vector>

#include "depth_train/depth_metrics.h"

namespace dcuprl {

struct EvalRow {
  std::string predictor, split, scaling;
  DepthErrors errors;
};

// The metric rows, and the lines after them (frames and observation error, spread of log depth, PoseNet's
// accuracy) as they are. InputError naming `source` and the line where the text is not such a table.
struct EvalTable {
  std::vector<EvalRow> rows;
  std::vector<std::string> notes;
};
EvalTable parse_eval_table(const std::string& text, const std::string& source);

}  // namespace dcuprl

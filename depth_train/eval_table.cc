#include "depth_train/eval_table.h"

#include <sstream>

#include "core/error.h"

namespace dcuprl {

EvalTable parse_eval_table(const std::string& text, const std::string& source) {
  std::istringstream in(text);
  std::string line;
  if (!std::getline(in, line) || line.rfind("predictor ", 0) != 0) {
    throw InputError(source + ": line 1: expected the header of a depth_train eval table (predictor pixels scaling AbsRel ...)");
  }
  EvalTable table;
  for (int number = 2; std::getline(in, line); ++number) {
    std::istringstream fields(line);
    EvalRow r;
    DepthErrors& e = r.errors;
    std::string rest;
    const bool is_row = table.notes.empty() && (fields >> r.predictor >> r.split >> r.scaling >> e.abs_rel >> e.sq_rel >> e.rmse >>
                                                e.rmse_log >> e.a1 >> e.a2 >> e.a3) && !(fields >> rest);
    if (is_row) {
      table.rows.push_back(r);
    } else if (table.rows.empty()) {
      throw InputError(source + ": line " + std::to_string(number) + ": expected a metric row (predictor pixels scaling and 7 numbers)");
    } else if (!line.empty()) {
      table.notes.push_back(line);
    }
  }
  if (table.rows.empty()) throw InputError(source + ": no metric rows after the header");
  return table;
}

}  // namespace dcuprl

// The depth curve: depth_train eval's tables of snapshots read back by iteration (PoseNet's ATE where the
// table has it), tabulated and drawn; a folder without tables, or a table without the rows, is named.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "../cli_runner.h"
#include "../input_error.h"
#include "depth_train/evaluation.h"
#include "evaluate/depth_curve.h"

using namespace dcuprl;
using dcuprl::testing::fresh_dir;
namespace fs = std::filesystem;

namespace {

void write_table(const std::string& path, double abs_rel, double a1, double constant, double ate) {
  EvalSummary s;
  EvalRow model{"model", "all_valid", "median", {}};
  model.errors = {abs_rel, 0.1, 0.4, 0.15, a1, 0.95, 0.98, 40};
  EvalRow other{"model", "gt_le_5m", "median", {}};
  other.errors = {0.9, 0.1, 0.4, 0.15, 0.1, 0.95, 0.98, 40};
  EvalRow flat{"constant", "all_valid", "median", {}};
  flat.errors = {constant, 0.7, 1.1, 0.46, 0.49, 0.67, 0.78, 40};
  s.rows = {other, model, flat};
  s.frames = 40;
  if (ate >= 0) {
    s.pose.snippets = 12, s.pose.stride = 4, s.pose.ate_mean = ate, s.pose.ate_std = 0.01, s.pose.re_deg_mean = 1.5;
  }
  std::ofstream(path) << format_eval_table(s);
}

std::string read(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

TEST(DepthCurve, SnapshotsTablesReadBackByIterationAndAreTabulated) {
  const std::string dir = fresh_dir("depth_curve");
  fs::create_directories(dir + "/posenet");
  fs::create_directories(dir + "/true");
  write_table(dir + "/posenet/it_000500.txt", 0.2, 0.7, 0.46, 0.0123);
  write_table(dir + "/posenet/it_000250.txt", 0.3, 0.5, 0.46, 0.0456);
  write_table(dir + "/true/it_000250.txt", 0.25, 0.6, 0.46, -1);
  std::ofstream(dir + "/posenet/notes.txt") << "not a table of a snapshot\n";
  const auto points = read_depth_curve(dir + "/posenet");
  ASSERT_EQ(points.size(), 2u);
  EXPECT_EQ(points[0].iteration, 250);
  EXPECT_DOUBLE_EQ(points[0].abs_rel, 0.3);  // the all_valid row, not the first
  EXPECT_DOUBLE_EQ(points[1].a1, 0.7);
  EXPECT_DOUBLE_EQ(points[1].constant_abs_rel, 0.46);
  EXPECT_NEAR(points[1].ate_m, 0.0123, 1e-9);
  EXPECT_EQ(read_depth_curve(dir + "/true")[0].ate_m, -1);

  const DepthCurveFiles f = write_depth_curve({{"PoseNet's poses", dir + "/posenet"}, {"true poses", dir + "/true"}},
                                              dir + "/out", "A curve", "evaluate depth-curve ...");
  const std::string summary = read(f.table);
  EXPECT_NE(summary.find("| PoseNet's poses | 500 | 0.2000 | 0.43 | 0.700 | 0.0123 | 0.2000 (500) |"), std::string::npos) << summary;
  EXPECT_NE(summary.find("| true poses | 250 | 0.2500 | 0.54 | 0.600 | - | 0.2500 (250) |"), std::string::npos) << summary;
  const std::string table = read(f.curve);
  EXPECT_NE(table.find("| iterations | PoseNet's poses: AbsRel | δ < 1.25 | PoseNet ATE m | true poses: AbsRel | δ < 1.25 |"),
            std::string::npos) << table;
  EXPECT_NE(table.find("| 250 | 0.3000 | 0.500 | 0.0456 | 0.2500 | 0.600 |"), std::string::npos) << table;
  EXPECT_NE(table.find("| 500 | 0.2000 | 0.700 | 0.0123 | | |"), std::string::npos) << table;
  EXPECT_NE(table.find("constant depth's AbsRel is 0.46"), std::string::npos) << table;
  const std::string svg = read(f.svg);
  EXPECT_EQ(svg.rfind("<svg", 0), 0u) << svg.substr(0, 80);
  EXPECT_NE(svg.find("0.5 x constant"), std::string::npos);
}

TEST(DepthCurve, AFolderWithoutTablesOrATableWithoutTheRowsIsNamed) {
  const std::string dir = fresh_dir("depth_curve_bad");
  fs::create_directories(dir + "/empty");
  fs::create_directories(dir + "/rows");
  std::string message = dcuprl::testing::input_error_of([&] { read_depth_curve(dir + "/empty"); });
  EXPECT_NE(message.find(dir + "/empty: no it_<iteration>.txt"), std::string::npos) << message;
  EvalSummary s;
  s.rows = {EvalRow{"model", "gt_le_5m", "median", {}}};
  std::ofstream(dir + "/rows/it_000010.txt") << format_eval_table(s);
  message = dcuprl::testing::input_error_of([&] { read_depth_curve(dir + "/rows"); });
  EXPECT_NE(message.find("it_000010.txt: no 'model' and 'constant' rows at all_valid, median"), std::string::npos) << message;
}

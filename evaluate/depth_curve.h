// The depth network's quality against training iterations: depth_train eval's tables of a run's snapshots
// (depth.snapshot_every), one folder of it_<iteration>.txt per series (for example PoseNet's poses and the
// true poses), drawn as AbsRel (median-scaled, every valid pixel) against iterations with the constant
// depth's level, and tabulated with δ < 1.25 and PoseNet's ATE where measured. No LibTorch here.
#pragma once
#include <string>
#include <vector>

namespace dcuprl {

struct DepthCurveSeries {
  std::string label, dir;
};

struct DepthCurvePoint {
  long long iteration = 0;
  double abs_rel = 0, a1 = 0, constant_abs_rel = 0;
  double ate_m = -1;  // -1: PoseNet not measured
};

// The points of one folder, by iteration; InputError naming the file where a table does not parse, or the
// folder where it holds no it_<iteration>.txt.
std::vector<DepthCurvePoint> read_depth_curve(const std::string& dir);

struct DepthCurveFiles {
  std::string svg, table, curve;
};
// out/curve.svg; out/table.md, a row a series (its last snapshot and its lowest AbsRel), and out/curve.md,
// a row a snapshot; the command, revision, machine and date above each table.
DepthCurveFiles write_depth_curve(const std::vector<DepthCurveSeries>& series, const std::string& out, const std::string& title,
                                  const std::string& command);

}  // namespace dcuprl

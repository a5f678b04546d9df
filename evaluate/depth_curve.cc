#include "evaluate/depth_curve.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>

#include "core/atomic_file.h"
#include "core/build_info.h"
#include "core/error.h"
#include "core/machine_info.h"
#include "depth_train/eval_table.h"
#include "evaluate/svg_plot.h"

namespace fs = std::filesystem;

namespace dcuprl {

namespace {

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot read");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

const EvalRow* find_row(const EvalTable& t, const std::string& predictor) {
  for (const EvalRow& r : t.rows) {
    if (r.predictor == predictor && r.split == "all_valid" && r.scaling == "median") return &r;
  }
  return nullptr;
}

}  // namespace

std::vector<DepthCurvePoint> read_depth_curve(const std::string& dir) {
  if (!fs::is_directory(dir)) throw InputError(dir + ": not a folder of depth_train eval tables (it_<iteration>.txt)");
  const std::regex name("it_0*([0-9]+)\\.txt");
  std::vector<DepthCurvePoint> points;
  for (const auto& entry : fs::directory_iterator(dir)) {
    std::smatch m;
    const std::string file = entry.path().filename().string();
    if (!std::regex_match(file, m, name)) continue;
    const EvalTable table = parse_eval_table(read_text(entry.path()), entry.path().string());
    const EvalRow* model = find_row(table, "model");
    const EvalRow* constant = find_row(table, "constant");
    if (!model || !constant) {
      throw InputError(entry.path().string() + ": no 'model' and 'constant' rows at all_valid, median (depth_train eval's table)");
    }
    DepthCurvePoint p;
    p.iteration = std::stoll(m[1].str());
    p.abs_rel = model->errors.abs_rel;
    p.a1 = model->errors.a1;
    p.constant_abs_rel = constant->errors.abs_rel;
    for (const std::string& note : table.notes) {
      const size_t at = note.find("ATE ");
      if (at != std::string::npos) std::sscanf(note.c_str() + at, "ATE %lf", &p.ate_m);
    }
    points.push_back(p);
  }
  if (points.empty()) throw InputError(dir + ": no it_<iteration>.txt (depth_train eval of a snapshot) in it");
  std::sort(points.begin(), points.end(), [](const auto& a, const auto& b) { return a.iteration < b.iteration; });
  return points;
}

DepthCurveFiles write_depth_curve(const std::vector<DepthCurveSeries>& series, const std::string& out, const std::string& title,
                                  const std::string& command) {
  if (series.empty()) throw InputError("--series: at least one LABEL=FOLDER");
  static const char* colors[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e"};
  std::vector<std::vector<DepthCurvePoint>> points;
  std::vector<PlotSeries> lines;
  std::set<long long> iterations;
  for (size_t i = 0; i < series.size(); ++i) {
    points.push_back(read_depth_curve(series[i].dir));
    PlotSeries line;
    line.label = series[i].label;
    line.color = colors[i % std::size(colors)];
    line.markers = true;
    for (const DepthCurvePoint& p : points.back()) {
      line.x.push_back(static_cast<double>(p.iteration));
      line.y.push_back(p.abs_rel);
      iterations.insert(p.iteration);
    }
    lines.push_back(line);
  }
  const long long first = *iterations.begin(), last = *iterations.rbegin();
  // The constant depth's AbsRel is the same held-out set's wherever it was measured: the first series' last.
  const double constant = points.front().back().constant_abs_rel;
  const std::pair<std::string, double> levels[] = {{"constant depth", constant}, {"0.5 x constant (the target)", 0.5 * constant}};
  for (const auto& [label, level] : levels) {
    PlotSeries flat;
    flat.label = label;
    flat.color = level == constant ? "#7f7f7f" : "#bcbd22";
    flat.dashed = true;
    flat.x = {static_cast<double>(first), static_cast<double>(last)};
    flat.y = {level, level};
    lines.push_back(flat);
  }
  fs::create_directories(out);
  DepthCurveFiles files{(fs::path(out) / "curve.svg").string(), (fs::path(out) / "table.md").string(),
                        (fs::path(out) / "curve.md").string()};
  write_file_atomically(files.svg, line_plot_svg(title, "depth training iterations", "AbsRel (median-scaled, held out)", lines));

  const std::string written = "Written " + utc_timestamp() + " by `" + command + "` at revision " + git_revision() + "; " +
                              machine_description() + ". ";
  char cell[96];
  std::ostringstream summary;
  std::snprintf(cell, sizeof cell, "%.4f", constant);
  summary << "# " << title << "\n\n" << written << "Each series' last snapshot and its lowest AbsRel, `depth_train eval` "
          << "on the held-out set, median-scaled, every valid pixel; the constant depth's AbsRel is " << cell
          << ". Every snapshot: [curve.md](curve.md).\n\n![AbsRel against iterations](curve.svg)\n\n"
          << "| series | iterations | AbsRel | x the constant's | δ < 1.25 | PoseNet ATE m | lowest AbsRel (iterations) |\n"
          << "|---|---|---|---|---|---|---|\n";
  for (size_t i = 0; i < series.size(); ++i) {
    const DepthCurvePoint& end = points[i].back();
    const auto low = std::min_element(points[i].begin(), points[i].end(), [](const auto& a, const auto& b) { return a.abs_rel < b.abs_rel; });
    summary << "| " << series[i].label << " | " << end.iteration << " |";
    std::snprintf(cell, sizeof cell, " %.4f | %.2f | %.3f |", end.abs_rel, end.abs_rel / end.constant_abs_rel, end.a1);
    summary << cell;
    if (end.ate_m >= 0) {
      std::snprintf(cell, sizeof cell, " %.4f |", end.ate_m);
      summary << cell;
    } else {
      summary << " - |";
    }
    std::snprintf(cell, sizeof cell, " %.4f (%lld) |\n", low->abs_rel, low->iteration);
    summary << cell;
  }
  write_file_atomically(files.table, summary.str());

  std::ostringstream md;
  md << "# " << title << ": every snapshot\n\n" << written << "Each row: `depth_train eval` of the model snapshot after "
     << "that many iterations (depth.snapshot_every) on the held-out set, median-scaled, every valid pixel; the constant "
     << "depth's AbsRel is " << constant << ".\n\n![AbsRel against iterations](curve.svg)\n\n| iterations |";
  std::vector<bool> has_ate;
  for (size_t i = 0; i < series.size(); ++i) {
    const bool ate = std::any_of(points[i].begin(), points[i].end(), [](const auto& p) { return p.ate_m >= 0; });
    has_ate.push_back(ate);
    md << " " << series[i].label << ": AbsRel | δ < 1.25 |" << (ate ? " PoseNet ATE m |" : "");
  }
  md << "\n|---|";
  for (size_t i = 0; i < series.size(); ++i) md << "---|---|" << (has_ate[i] ? "---|" : "");
  md << "\n";
  for (long long it : iterations) {
    md << "| " << it << " |";
    for (size_t i = 0; i < series.size(); ++i) {
      const auto p = std::find_if(points[i].begin(), points[i].end(), [&](const auto& q) { return q.iteration == it; });
      if (p == points[i].end()) {
        md << " | |" << (has_ate[i] ? " |" : "");
        continue;
      }
      std::snprintf(cell, sizeof cell, " %.4f | %.3f |", p->abs_rel, p->a1);
      md << cell;
      if (has_ate[i]) {
        if (p->ate_m >= 0) {
          std::snprintf(cell, sizeof cell, " %.4f |", p->ate_m);
          md << cell;
        } else {
          md << " |";
        }
      }
    }
    md << "\n";
  }
  write_file_atomically(files.curve, md.str());
  return files;
}

}  // namespace dcuprl

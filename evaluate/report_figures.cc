#include "evaluate/report_figures.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <map>
#include <memory>
#include <set>
#include <string>

#include "collect/world.h"
#include "core/atomic_file.h"
#include "evaluate/report.h"
#include "evaluate/report_render.h"
#include "evaluate/svg_plot.h"
#include "evaluate/world_outline.h"

namespace fs = std::filesystem;

namespace dcuprl {

namespace {

const char* kColors[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f"};

std::string safe_name(std::string s) {
  for (char& c : s) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_') c = '_';
  }
  return s;
}

class FileWriter {
 public:
  explicit FileWriter(const fs::path& out) : out_(out) {}
  void text(const std::string& name, const std::string& text) {
    write_file_atomically((out_ / name).string(), text);
    written_.push_back((out_ / name).string());
  }
  void copy(const std::string& source, const std::string& name) {
    fs::copy_file(source, out_ / name, fs::copy_options::overwrite_existing);
    written_.push_back((out_ / name).string());
  }
  void record(const std::string& name) { written_.push_back((out_ / name).string()); }
  const fs::path& out() const { return out_; }
  std::vector<std::string>& written() { return written_; }

 private:
  fs::path out_;
  std::vector<std::string> written_;
};

// Obstacles at flight altitude, a sample of trajectories, every crash point; and the crashes as CSV.
void write_map(ReportEvaluation& e, const std::string& stem, const std::vector<std::array<double, 4>>& walls, int map_episodes,
               FileWriter& files) {
  const size_t drawn = static_cast<size_t>(map_episodes);
  MapFigure fig;
  fig.title = e.label + " on " + e.world + ": " + std::to_string(std::min(e.records.size(), drawn)) + " of " +
              std::to_string(e.records.size()) + " episodes";
  fig.walls = walls;
  std::string crash_csv = "episode,seed,x,y,step,obstacle\n";
  for (size_t i = 0; i < e.records.size(); ++i) {
    const EpisodeRecord& r = e.records[i];
    const auto& p = r.trace.pose;
    if (p.size() < 4) continue;
    if (i < drawn) {
      MapPath path;
      path.color = r.outcome.crashed ? "#ff7f0e" : "#2ca02c";
      for (size_t k = 0; k + 4 <= p.size(); k += 4) path.points.push_back({p[k], p[k + 1]});
      fig.paths.push_back(std::move(path));
      fig.starts.push_back({p[0], p[1]});
    }
    if (r.outcome.crashed) {
      const double x = p[p.size() - 4], y = p[p.size() - 3];
      fig.crashes.push_back({x, y});
      crash_csv += std::to_string(r.episode) + "," + std::to_string(r.outcome.seed) + "," + format_number("%.4f", x) + "," +
                   format_number("%.4f", y) + "," + std::to_string(r.outcome.steps) + "," + r.crash_obstacle + "\n";
    }
  }
  const std::string base = "map_" + stem;
  e.map_svg = base + ".svg";
  e.map_crashes_csv = base + "_crashes.csv";
  files.text(e.map_svg, map_svg(fig));
  files.text(e.map_crashes_csv, crash_csv);
}

// The first success and the first crash (the map alone where no frames were kept).
void write_videos(ReportEvaluation& e, const std::string& stem, std::vector<std::string>& problems, FileWriter& files) {
  EpisodeRenderRequest r;
  r.episodes = e.episodes_path;
  const std::string folder = "videos/" + stem;
  r.out_dir = (files.out() / folder).string();
  try {
    for (RenderedEpisode v : render_episodes(r)) {
      v.path = folder + "/" + fs::path(v.path).filename().string();
      v.poster = folder + "/" + fs::path(v.poster).filename().string();
      files.record(v.path);
      files.record(v.poster);
      e.videos.push_back(std::move(v));
    }
  } catch (const std::exception& ex) {
    problems.push_back(e.episodes_path + ": no videos: " + ex.what());
  }
}

// Moving average of the training return and the periodic evaluation's return, per agent.
void write_curves(WorldCurves& c, FileWriter& files) {
  std::vector<PlotSeries> series;
  std::string csv = "method,seed,series,step,value\n";
  for (size_t k = 0; k < c.agents.size(); ++k) {
    const AgentCurve& a = c.agents[k];
    PlotSeries train{a.label + " train", kColors[k % 8], {}, {}, false, false, {}, {}};
    PlotSeries eval{a.label + " eval", kColors[k % 8], {}, {}, true, true, {}, {}};
    std::vector<double> returns;
    for (const MetricPoint& p : a.train_return) {
      train.x.push_back(static_cast<double>(p.step));
      returns.push_back(p.value);
    }
    train.y = moving_average(returns, kTrainingReturnAverageEpisodes);
    for (size_t i = 0; i < train.x.size(); ++i) {
      csv += a.label + "," + a.seed + ",train_return," + format_number("%.0f", train.x[i]) + "," + format_number("%.6g", returns[i]) + "\n";
    }
    for (const MetricPoint& p : a.eval_mean_return) {
      eval.x.push_back(static_cast<double>(p.step));
      eval.y.push_back(p.value);
      // The value as the registry's text (what this file has always held).
      csv += a.label + "," + a.seed + ",eval_mean_return," + std::to_string(p.step) + "," + sqlite_real_text(p.value) + "\n";
    }
    series.push_back(std::move(train));
    series.push_back(std::move(eval));
  }
  const std::string base = "curves_" + safe_name(c.world);
  c.svg = base + ".svg";
  c.csv = base + ".csv";
  files.text(c.svg, line_plot_svg("Return during training on " + c.world, "environment step", "episode return", series));
  files.text(c.csv, csv);
}

// Over training seeds: every seed's moving success and the IQM with its interval, a column a group; the
// IQM band of the periodic evaluation's success fraction, a line a training label.
void write_seed_figures(WorldSeeds& w, FileWriter& files) {
  const std::string stem = safe_name(w.world);
  if (!w.table.rows.empty()) {
    std::vector<IntervalCategory> categories;
    for (const SeedGroup& g : w.groups) {
      if (g.seeds.size() < 2) continue;
      IntervalCategory c{g.label, kColors[categories.size() % 8], {}, 100 * g.moving_success.estimate,
                         100 * g.moving_success.ci.lo, 100 * g.moving_success.ci.hi};
      for (const SeedScore& s : g.seeds) c.points.push_back(100 * s.moving_success_rate);
      categories.push_back(std::move(c));
    }
    w.svg = "seeds_" + stem + ".svg";
    files.text(w.svg, interval_plot_svg("Moving success over training seeds on " + w.world, "moving success %", categories, 0, 100));
  }
  if (!w.curves.empty()) {
    std::vector<PlotSeries> series;
    for (size_t k = 0; k < w.curves.size(); ++k) {
      const SeedCurveBand& c = w.curves[k];
      PlotSeries s{c.label + " (" + std::to_string(c.seeds.size()) + " seeds)", kColors[k % 8], {}, {}, false, true, {}, {}};
      for (size_t i = 0; i < c.band.steps.size(); ++i) {
        s.x.push_back(static_cast<double>(c.band.steps[i]));
        s.y.push_back(c.band.iqm[i].estimate);
        s.lo.push_back(c.band.iqm[i].ci.lo);
        s.hi.push_back(c.band.iqm[i].ci.hi);
      }
      series.push_back(std::move(s));
    }
    w.curves_svg = "curves_seeds_" + stem + ".svg";
    files.text(w.curves_svg, line_plot_svg("Periodic evaluation's success over training seeds on " + w.world, "environment step",
                                           "success fraction (IQM over seeds)", series));
  }
}

}  // namespace

std::vector<std::string> evaluation_file_stems(const std::vector<ReportEvaluation>& evaluations) {
  std::vector<std::string> stems;
  std::set<std::string> taken;
  for (const ReportEvaluation& e : evaluations) {
    std::string stem = safe_name(e.world) + "_" + safe_name(e.label);
    if (!taken.insert(stem).second) stem += "_run" + std::to_string(e.run_id), taken.insert(stem);
    stems.push_back(stem);
  }
  return stems;
}

std::vector<std::string> write_report_figures(ReportModel& model, const ReportRequest& req) {
  FileWriter files(req.out);
  std::map<std::string, std::shared_ptr<const World>> worlds;
  std::map<std::string, std::vector<std::array<double, 4>>> outlines;
  const std::vector<std::string> stems = evaluation_file_stems(model.evaluations);
  for (size_t i = 0; i < model.evaluations.size(); ++i) {
    ReportEvaluation& e = model.evaluations[i];
    if (e.records.empty()) continue;
    auto& w = worlds[e.world];
    auto& walls = outlines[e.world];
    if (!w) w = World::load(e.world), walls = obstacle_outline(*w, w->spec().vehicle.altitude_m);
    write_map(e, stems[i], walls, req.map_episodes, files);
  }
  for (size_t i = 0; i < model.evaluations.size(); ++i) {
    ReportEvaluation& e = model.evaluations[i];
    if (req.videos && !e.records.empty()) write_videos(e, stems[i], model.problems, files);
  }
  for (WorldCurves& c : model.curves) write_curves(c, files);
  for (WorldSeeds& w : model.over_seeds) write_seed_figures(w, files);
  for (const DepthSamples& s : model.depth_samples) files.copy(s.source, s.name);
  for (WorldResults& r : model.results) {
    r.csv = "results_" + safe_name(r.world) + ".csv";
    files.text(r.csv, table_csv(r.table));
  }
  return files.written();
}

}  // namespace dcuprl

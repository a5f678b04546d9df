// `evaluate report`: from the run registry and the episode files alone (nothing is simulated again), the
// report of one runs folder: report/index.html (self-contained apart from the image files beside it) and
// report/summary.md with the paper's tables (success and crash counts, Wilson 95% intervals, path length,
// speed; baselines included), learning curves, top-down trajectory maps with every crash point, the
// depth-quality table with sample frames, every run that fed it (status, config, revision, seed, time),
// and, where a method has 2 or more training seeds, rliable's statistics over them (report_seeds.h), also
// as report/results.json.
// Runs that failed or did not finish are listed at the top, never left out silently.
// Three steps, one file each: gather the sections from the registry and the episode files
// (report_model.h), draw the files beside the report (report_figures.h), render the two texts (report_render.h).
#pragma once
#include <string>
#include <vector>

namespace dcuprl {

struct ReportRequest {
  std::string runs_dir, out, registry_path = "runs/registry.sqlite";
  int map_episodes = 20;  // trajectories drawn per map (every crash point is drawn)
  bool videos = true;     // videos/: the first success and first crash of every evaluation (evaluate render)
};

struct ReportResult {
  std::string index_html, summary_md;
  std::vector<std::string> files;     // everything written, report files included
  std::vector<std::string> problems;  // runs that failed or did not finish, missing files
  int evaluations = 0;
};

ReportResult write_report(const ReportRequest& request);

struct ReportModel;
// The files of a gathered model into request.out: figures, index.html, summary.md, results.json.
ReportResult write_report_files(ReportModel& model, const ReportRequest& request);

}  // namespace dcuprl

// What `evaluate report` shows, gathered before any of it is drawn or written: every section of the
// report as plain data (tables of text, the evaluations with their episodes, the learning-curve series),
// read from the run registry through its typed reads and from the episode files it names.
//
// Contract: gather_report reads; it writes no file. The names of the files the report writes beside it
// (maps, curves, CSV files, videos, depth samples) stay empty until report_figures fills them in; the
// renderers (report_render.h) turn a model, gathered or made by hand, into index.html and summary.md.
// Runs outside the runs folder are left out; of several rows of one stage and name, the newest counts,
// and every row that did not finish is a problem, listed first in the report.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "core/registry.h"
#include "evaluate/episode_video.h"
#include "evaluate/episodes_file.h"
#include "evaluate/seed_statistics.h"
#include "evaluate/statistics.h"

namespace dcuprl {

struct ReportRequest;

// A table as the report writes it, to HTML, Markdown and CSV alike.
struct ReportTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};

// One evaluation (the newest run of one evaluate folder, merged shards counted once).
struct ReportEvaluation {
  int64_t run_id = 0;
  std::string episodes_path, policy, input, world;
  std::string label;  // the policy, marked where it trained on ground-truth depth or flew other frames (evaluation_label)
  std::string training_seed;  // the agent's rl_train run.seed; empty for a baseline or an agent without an rl_train row
  EpisodesHeader header;
  // Every episode; the trajectory only for the first map_episodes and for every crash (its last pose).
  std::vector<EpisodeRecord> records;
  EvalStats stats;
  // Filled in by report_figures (paths relative to the report folder):
  std::string map_svg, map_crashes_csv;
  std::vector<RenderedEpisode> videos;
};

struct WorldResults {
  std::string world;
  ReportTable table;
  std::string csv;  // file name, filled in by report_figures
};

// One rl_train run's learning curve.
struct AgentCurve {
  std::string label, seed;
  std::vector<MetricPoint> train_return, eval_mean_return;
  std::vector<MetricPoint> eval_successes;  // the periodic evaluation's successes
  int64_t eval_episodes = 0;                // of its episodes (rl.eval_episodes; 0 where not recorded)
};

constexpr int kTrainingReturnAverageEpisodes = 10;  // the curves' moving average of the training return

struct WorldCurves {
  std::string world;
  std::vector<AgentCurve> agents;       // in method order
  std::vector<int64_t> eval_episodes;  // the periodic evaluation's episode counts (rl.eval_episodes), distinct
  std::string svg, csv;                 // file names, filled in by report_figures
};

// One training seed's evaluation within a group over seeds.
struct SeedScore {
  std::string seed;
  int64_t run_id = 0, episodes = 0;
  double success_rate = 0, moving_success_rate = 0, mean_speed_m_s = 0, mean_path_m = 0;
};

// The evaluations of one label (method and input, the training seed left out) on one world, one a training
// seed, and their IQM over the seeds with 95% stratified bootstrap intervals (seed_statistics.h), which
// are set only where there are 2 or more seeds.
struct SeedGroup {
  std::string label, policy, input;
  std::vector<SeedScore> seeds;  // by seed
  IntervalEstimate success, moving_success, speed_m_s, path_m;
  // The probability that depth_cuprl (the predicted-depth group) improves on this group's moving success,
  // where both have 2 or more seeds and this group is not depth_cuprl's own.
  bool has_improvement = false;
  IntervalEstimate improvement;
};

// One training label's periodic-evaluation success fraction (successes / episodes), its IQM over seeds.
struct SeedCurveBand {
  std::string label;
  std::vector<std::string> seeds;
  CurveBand band;
};

// A world's statistics over training seeds (report_seeds.h).
struct WorldSeeds {
  std::string world;
  std::vector<SeedGroup> groups;      // every label of a trained agent, 1 seed or more, in method order
  std::vector<SeedCurveBand> curves;  // the training labels with 2 or more seeds
  std::vector<std::string> notes;     // evaluations left out of the groups, and why
  ReportTable table;                  // one row a group of 2 or more seeds (without rows or curves, no section)
  std::string svg, curves_svg;        // file names, filled in by report_figures
};

// A depth_eval run's sample sheet: the file it recorded and the name of its copy in the report folder.
struct DepthSamples {
  std::string source, name;
};

struct RunConfiguration {
  int64_t id = 0;
  std::string stage_and_name, config_text;  // config_text: the recorded configuration, indented JSON
};

struct ReportModel {
  std::string title, runs_dir, registry_path, written_at, revision;
  std::string source;                 // what the report was written from, as its header says
  std::string scale;                  // the scale of the runs behind the report, against the paper's
  std::vector<std::string> problems;  // runs that failed or did not finish, missing files
  std::vector<ReportEvaluation> evaluations;  // by world, then method order
  std::vector<WorldResults> results;          // by world
  std::vector<WorldCurves> curves;            // by world
  std::vector<WorldSeeds> over_seeds;         // by world: the worlds with a trained agent's evaluation or curve
  std::vector<std::string> depth_training;    // what trained the depth network, a note a run
  ReportTable depth;                          // depth_eval's metrics, every row of every run
  std::vector<std::string> depth_notes;       // lines after the depth table: PoseNet's accuracy, a kept eval.txt's notes
  std::vector<DepthSamples> depth_samples;
  ReportTable runs;
  ReportTable job_times;               // seconds by kind of job over the runs (result parts only)
  std::vector<std::string> revisions;  // distinct, sorted
  std::vector<RunConfiguration> configurations;
};

// Reads the registry and the episode files; InputError where an episodes file cannot be read.
ReportModel gather_report(const Registry& registry, const ReportRequest& request);

// The results table of a world: its header, and the row of one evaluation (notes: what else to say of it,
// after the baseline and hovering marks).
std::vector<std::string> results_header();
// The depth quality table's header: the run, its data, then depth_train eval's columns.
std::vector<std::string> depth_metrics_header();
std::vector<std::string> results_row(const ReportEvaluation& e, const std::string& checkpoint, std::vector<std::string> notes);

// The methods' order in tables and figures (depth_cuprl first, the baselines last; unknown ones after them).
int method_rank(const std::string& method);
// random, circle, stationary: no training, no training seed.
bool is_baseline(const std::string& method);

// A method's name, marked where it flew ground-truth depth (the upper bound beside the same method on the
// network's depth): what tells the two apart in curves, maps and their file names.
std::string agent_label(const std::string& method, bool groundtruth);
// An evaluation's label from its policy and input: agent_label of what the agent trained on, and where it
// flew other frames, "_on_groundtruth" or "_on_predicted" (depth_cuprl_on_groundtruth: trained on the
// network's depth, flown on the simulator's).
std::string evaluation_label(const std::string& policy, const std::string& input);

// printf of one number ("%.3f", ...), the report's only number formatting.
std::string format_number(const char* format, double value);

}  // namespace dcuprl

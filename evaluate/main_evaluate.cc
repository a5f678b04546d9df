// evaluate: run deterministic episodes of a trained agent or a baseline and store every one (run), join
// shards (merge), and write the report of a runs folder (report).
#include <ATen/Parallel.h>

#include <cstdio>
#include <filesystem>

#include <opencv2/core.hpp>

#include "core/blocks.h"
#include "core/cli.h"
#include "core/error.h"
#include "core/threads.h"
#include "depth_train/precision.h"
#include "evaluate/depth_curve.h"
#include "evaluate/episode_video.h"
#include "evaluate/evaluator.h"
#include "evaluate/report.h"
#include "evaluate/results_parts.h"

int main(int argc, char** argv) {
  using namespace dcuprl;
  CLI::App app("Evaluate agents and baselines over many stored episodes, and write reports.", "evaluate");
  app.require_subcommand(1);
  app.fallthrough();
  CommonOptions common;
  add_common_options(app, common);

  EvaluationRequest req;
  std::string shard = "0/1";
  int64_t episodes = 0;
  CLI::App* run = app.add_subcommand("run", "N deterministic episodes of an agent (--agent) or a baseline (--policy)");
  run->add_option("--agent", req.agent, "rl_train output folder (its checkpoint/ and best/)");
  run->add_option("--policy", req.policy, "baseline instead of an agent: random | circle | stationary");
  run->add_option("--world", req.world, "shipped world name, world folder or procedural:SEED")->capture_default_str();
  run->add_option("--episodes", episodes, "episodes in all shards together (default evaluate.episodes)")
      ->check(CLI::PositiveNumber);
  run->add_option("--seed", req.seed, "evaluation seed; episode k's seed derives from (seed, k)")->capture_default_str();
  run->add_option("--out", req.out, "output folder, e.g. runs/quick/eval/stage2/depth_cuprl")->required();
  run->add_option("--episode", req.episode, "run only this episode, alone, with frames, to <out>/episode_K.h5");
  run->add_option("--shard", shard, "i/n: run the i-th of n contiguous episode ranges (0-based)")->capture_default_str();
  run->add_flag("--resume", req.resume, "continue an interrupted evaluation in --out (complete blocks are kept)");
  run->add_option("--checkpoint", req.checkpoint, "last | best | STEP")->capture_default_str();
  run->add_option("--depth-source", req.depth_source, "model | groundtruth (default: as the agent was trained)");
  run->add_option("--device", req.device, "cpu | cuda")->capture_default_str();
  std::string precision;
  run->add_option("--precision", precision, "fp32 | bf16 (depth network and agent trunk): override evaluate.precision");
  std::string actions;
  run->add_option("--actions", actions, "mean (the paper's evaluation) | sampled (the agent's training actions, noise "
                  "from the episode's seed): override evaluate.actions");

  std::vector<std::string> shards;
  std::string merge_out;
  CLI::App* merge = app.add_subcommand("merge", "join the shard folders of one evaluation");
  merge->add_option("shards", shards, "shard output folders")->required();
  merge->add_option("--out", merge_out, "merged output folder")->required();

  EpisodeRenderRequest render;
  CLI::App* render_cmd = app.add_subcommand("render", "an episode of a stored evaluation as an MP4 (or a PNG strip): camera, "
                                            "observation, top-down map; no simulation");
  render_cmd->add_option("episodes", render.episodes, "episodes.h5 (or episode_K.h5), or the evaluation folder holding it")->required();
  render_cmd->add_option("--episode", render.select, "global episode index (repeatable; default: the first success and the first crash)");
  render_cmd->add_option("--out", render.out_dir, "output folder (default: <evaluation folder>/videos)");
  render_cmd->add_option("--format", render.format, "mp4 (H.264 where the encoder exists, else MPEG-4) | png (a strip of frames)")
      ->capture_default_str();
  render_cmd->add_option("--speed", render.speed, "playback speed over real time (1 frame a decision: 5 a second, 1.25 at action repeat 4)")
      ->capture_default_str();
  render_cmd->add_option("--strip-frames", render.strip_frames, "png: frames in the strip, evenly spaced")->capture_default_str();

  ReportRequest report;
  CLI::App* report_cmd = app.add_subcommand("report", "report/index.html and summary.md of a runs folder");
  report_cmd->add_option("--runs", report.runs_dir, "runs folder, e.g. runs/quick")->required();
  report_cmd->add_option("--out", report.out, "report folder, e.g. runs/quick/report")->required();
  report_cmd->add_option("--map-episodes", report.map_episodes, "trajectories per map")->capture_default_str()->check(CLI::NonNegativeNumber);
  bool no_videos = false;
  report_cmd->add_flag("--no-videos", no_videos, "skip the videos of each evaluation's first success and first crash");

  std::vector<std::string> part_dirs;
  std::string parts_out;
  CLI::App* aggregate_cmd = app.add_subcommand("aggregate", "the report of a run kept as result parts (the workflow's "
                                               "parts/part<N>/ folders): whatever parts are given, the missing ones named");
  aggregate_cmd->add_option("parts", part_dirs, "part folders (manifest.json, eval/, rl/)")->required();
  aggregate_cmd->add_option("--out", parts_out, "report folder")->required();

  std::vector<std::string> curve_series;
  std::string curve_out, curve_title = "Held-out AbsRel against depth iterations";
  CLI::App* curve_cmd = app.add_subcommand("depth-curve", "the depth network's held-out AbsRel against iterations: "
                                           "depth_train eval tables of snapshots (it_<iteration>.txt), a series a folder");
  curve_cmd->add_option("--series", curve_series, "LABEL=FOLDER of it_<iteration>.txt (repeatable)")->required();
  curve_cmd->add_option("--out", curve_out, "folder for curve.svg and table.md")->required();
  curve_cmd->add_option("--title", curve_title, "the figure's and the table's title")->capture_default_str();

  return run_cli(app, argc, argv, [&] {
    Config config = load_config(common);
    allow_other_sections(config, "evaluate");
    if (*run) configured_precision(config, "evaluate.precision", precision, req.device);
    if (!actions.empty()) config.set_override("evaluate.actions=" + actions);
    const EvaluationSettings settings = read_evaluation_settings(config);
    config.check_all_keys_known();
    if (common.print_config) {
      std::fputs(config.resolved_yaml().c_str(), stdout);
      return;
    }
    cv::setNumThreads(1);
    at::set_num_threads(thread_budget());
    if (*run) {
      if (req.device != "cpu" && req.device != "cuda") throw InputError("--device " + req.device + ": expected cpu or cuda");
      const Shard sh = parse_shard(shard);
      req.shard_index = sh.index;
      req.shard_count = sh.count;
      req.episodes = episodes > 0 ? episodes : settings.episodes;
      req.registry_path = common.registry_path;
      const EvaluationSummary s = run_evaluation(settings, req, stage_config_json(config));
      std::printf("%s: %s", s.out.c_str(), format_evaluation_summary(s).c_str());
    } else if (*render_cmd) {
      if (render.out_dir.empty()) {
        const std::filesystem::path in = render.episodes;
        render.out_dir = ((std::filesystem::is_directory(in) ? in : in.parent_path()) / "videos").string();
      }
      for (const RenderedEpisode& e : render_episodes(render)) {
        std::printf("episode %lld (%s): %s, %d frames %dx%d at %.3g frames/s, %s%s; still %s\n", static_cast<long long>(e.episode),
                    e.role.c_str(), e.path.c_str(), e.frames, e.width, e.height, e.fps, e.codec.c_str(),
                    e.camera ? "" : ", map only (no frames stored)", e.poster.c_str());
      }
    } else if (*merge) {
      const EvaluationSummary s = merge_evaluations(shards, merge_out, common.registry_path);
      std::printf("%s: %s", s.out.c_str(), format_evaluation_summary(s).c_str());
    } else if (*curve_cmd) {
      std::vector<DepthCurveSeries> series;
      std::string command = "evaluate depth-curve";
      for (const std::string& s : curve_series) {
        const size_t eq = s.find('=');
        if (eq == std::string::npos || eq == 0) throw InputError("--series '" + s + "': expected LABEL=FOLDER");
        series.push_back({s.substr(0, eq), s.substr(eq + 1)});
        command += " --series '" + s + "'";
      }
      command += " --out " + curve_out + " --title '" + curve_title + "'";
      const DepthCurveFiles f = write_depth_curve(series, curve_out, curve_title, command);
      std::printf("depth-curve: %s\n             %s\n             %s\n", f.svg.c_str(), f.table.c_str(), f.curve.c_str());
    } else if (*aggregate_cmd) {
      const ReportResult r = write_parts_report(part_dirs, parts_out);
      std::printf("aggregate: %s (%d evaluations, %zu files)\n           %s\n", r.index_html.c_str(), r.evaluations, r.files.size(),
                  r.summary_md.c_str());
      for (const auto& p : r.problems) std::printf("problem: %s\n", p.c_str());
    } else {
      report.registry_path = common.registry_path;
      report.videos = !no_videos;
      const ReportResult r = write_report(report);
      std::printf("report: %s (%d evaluations, %zu files)\n        %s\n", r.index_html.c_str(), r.evaluations, r.files.size(),
                  r.summary_md.c_str());
      for (const auto& p : r.problems) std::printf("problem: %s\n", p.c_str());
    }
  });
}

#include "depth_train/evaluation.h"

#include <cmath>
#include <cstdio>
#include <filesystem>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/h5.h"
#include "core/progress.h"
#include "core/registry.h"
#include "core/sha256.h"
#include "collect/observation.h"
#include "depth_train/depth_model.h"
#include "depth_train/depth_sample_image.h"
#include "depth_train/frame_store.h"
#include "depth_train/model_file.h"
#include "depth_train/torch_device.h"

namespace fs = std::filesystem;

namespace dcuprl {

namespace {

size_t frame_pixels(const StoredSequence& s) { return static_cast<size_t>(s.width) * static_cast<size_t>(s.height); }

// The evaluation's metrics over every req.every-th frame of the store; up to four frames of the first frame
// size go to sample_rows (RGB | ground truth | prediction).
EvalSummary measure_depth(const DepthModel& model, const FrameStore& store, const EvalRequest& req,
                          std::vector<cv::Mat>& sample_rows) {
  const double far = store.far_m();
  struct Cell {
    std::string predictor, split, scaling;
    DepthErrorAccumulator acc;
  };
  // The constant baseline predicts 1 m everywhere: median-scaled it becomes each image's median depth; with
  // the "metric" scale it uses the dataset's median depth (computed below, in a first pass over a sample).
  std::vector<double> gt_medians;
  std::vector<float> gt, pred;
  std::vector<uint8_t> rgb;
  for (size_t i = 0; i < store.sequences().size(); ++i) {
    gt.resize(frame_pixels(store.sequences()[i]));
    for (int64_t t = 0; t < store.sequences()[i].frames; t += std::max(1, req.every) * 10) {
      store.read_depth(i, t, gt.data());
      std::vector<double> v;
      for (float d : gt) if (d > 1e-3f && d < far) v.push_back(d);
      if (!v.empty()) gt_medians.push_back(median_of(v));
    }
  }
  const double constant_metric = gt_medians.empty() ? 1.0 : median_of(gt_medians);
  std::vector<Cell> cells;
  for (const char* predictor : {"model", "constant"}) {
    for (auto [split, max_depth] : {std::pair<const char*, double>{"all_valid", far}, {"gt_le_5m", 5.0 + 1e-6}}) {
      cells.push_back({predictor, split, "median", DepthErrorAccumulator(DepthScaling::median, 1.0, max_depth)});
      const double fixed = std::string(predictor) == "model" ? 1.0 : constant_metric;
      cells.push_back({predictor, split, "metric", DepthErrorAccumulator(DepthScaling::fixed, fixed, max_depth)});
    }
  }
  EvalSummary summary;
  double obs_error = 0, spread_pred = 0, spread_gt = 0;
  int64_t total_frames = 0, spread_frames = 0;
  for (const auto& s : store.sequences()) total_frames += (s.frames + req.every - 1) / std::max(1, req.every);
  Progress progress("depth_train eval", static_cast<uint64_t>(total_frames), "frames");
  for (size_t i = 0; i < store.sequences().size(); ++i) {
    const StoredSequence& seq = store.sequences()[i];
    const int W = static_cast<int>(seq.width), H = static_cast<int>(seq.height);
    const size_t pixels = frame_pixels(seq);  // the model predicts at the frame size (network_input.h)
    const std::vector<float> ones(pixels, 1.0f);
    gt.resize(pixels);
    pred.resize(pixels * 32);
    rgb.resize(pixels * 32 * 3);
    std::vector<int64_t> frames;
    for (int64_t t = 0; t < seq.frames; t += std::max(1, req.every)) frames.push_back(t);
    for (size_t start = 0; start < frames.size(); start += 32) {
      const size_t n = std::min<size_t>(32, frames.size() - start);
      for (size_t k = 0; k < n; ++k) store.read_rgb(i, frames[start + k], rgb.data() + k * pixels * 3);
      model.predict(rgb.data(), static_cast<int64_t>(n), W, H, pred.data());
      for (size_t k = 0; k < n; ++k) {
        store.read_depth(i, frames[start + k], gt.data());
        const float* p = pred.data() + k * pixels;
        for (Cell& c : cells) c.acc.add(gt.data(), c.predictor == "model" ? p : ones.data(), pixels);
        const LogDepthSpread spread = log_depth_spread(gt.data(), p, pixels, far);
        if (spread.valid) {
          spread_pred += spread.prediction;
          spread_gt += spread.ground_truth;
          ++spread_frames;
        }
        const auto obs_gt = depth_observation(gt.data(), W, H, far), obs_pred = depth_observation(p, W, H, far);
        double e = 0;
        for (size_t j = 0; j < obs_gt.size(); ++j) e += std::abs(int(obs_gt[j]) - int(obs_pred[j]));
        obs_error += e / static_cast<double>(obs_gt.size());
        ++summary.frames;
        if (!req.samples_png.empty() && sample_rows.size() < 4 && frames[start + k] % 20 == 0) {
          const cv::Mat row = depth_sample_row(rgb.data() + k * pixels * 3, gt.data(), p, W, H);
          // One sheet: rows of one frame size (a store may mix sizes).
          if (sample_rows.empty() || sample_rows.front().size() == row.size()) sample_rows.push_back(row);
        }
      }
      progress.advance(n);
    }
  }
  progress.finish();
  summary.observation_mae = summary.frames ? obs_error / static_cast<double>(summary.frames) : 0;
  if (spread_frames) {
    summary.log_spread_prediction = spread_pred / static_cast<double>(spread_frames);
    summary.log_spread_ground_truth = spread_gt / static_cast<double>(spread_frames);
  }
  for (Cell& c : cells) summary.rows.push_back({c.predictor, c.split, c.scaling, c.acc.mean()});
  return summary;
}

// What the registry row records as the run's configuration: the flags it ran with.
std::string eval_config_json(const EvalRequest& req) {
  nlohmann::json run = {{"model", req.model},   {"data", req.data},       {"every", req.every}, {"pose_stride", req.pose_stride},
                        {"device", req.device}, {"samples", req.samples_png}, {"precision", precision_name(req.precision)},
                        {"inference_graph", depth_graph_name(req.graph)}};
  return nlohmann::json{{"run", run}}.dump();
}

}  // namespace

EvalSummary run_eval(const EvalRequest& req) {
  // Inputs are checked before the run gets its registry row (as training does): a bad path leaves none.
  auto model = DepthModel::load(req.model, req.device, 32, req.precision, req.graph);
  auto store = open_frame_store(req.data);
  for (const StoredSequence& s : store->sequences()) {
    if (!s.has_depth) throw InputError(req.data + ": " + s.name + ": no ground-truth depth to evaluate against");
  }
  Registry registry(req.registry_path);
  const int64_t run_id = registry.start_run("depth_eval", req.model + " on " + req.data, eval_config_json(req), false);
  EvalSummary summary;
  registry.record_run(run_id, [&] {
    registry.add_input(run_id, registry.run_of_artifact(req.model), req.model, model->sha256());
    if (fs::is_regular_file(req.data)) {
      registry.add_input(run_id, registry.run_of_artifact(req.data), req.data, sha256_file(req.data));
    }
    std::vector<cv::Mat> sample_rows;
    summary = measure_depth(*model, *store, req, sample_rows);
    for (const EvalRow& r : summary.rows) {
      const DepthErrors& e = r.errors;
      registry.add_depth_metrics(run_id, {req.data, r.predictor, r.split, r.scaling, e.abs_rel, e.sq_rel, e.rmse,
                                          e.rmse_log, e.a1, e.a2, e.a3});
    }
    registry.add_metric(run_id, 0, "observation_mae_uint8", summary.observation_mae);
    registry.add_metric(run_id, 0, "log_depth_spread_prediction", summary.log_spread_prediction);
    registry.add_metric(run_id, 0, "log_depth_spread_ground_truth", summary.log_spread_ground_truth);
    if (req.pose_stride > 0) {
      const DepthModelMeta meta = read_depth_model_meta(req.model);
      DispResNet disp(meta.layers, 1);
      PoseResNet pose;
      load_depth_model(req.model, disp, &pose);
      const torch::Device device = torch_device(req.device);
      pose->to(device);
      summary.pose = measure_pose_accuracy(pose, *store, meta.width, meta.height, req.pose_stride, device);
      if (summary.pose.snippets > 0) {
        registry.add_metric(run_id, 0, "pose_snippets", static_cast<double>(summary.pose.snippets));
        registry.add_metric(run_id, 0, "pose_stride", summary.pose.stride);
        registry.add_metric(run_id, 0, "pose_ate_mean", summary.pose.ate_mean);
        registry.add_metric(run_id, 0, "pose_ate_std", summary.pose.ate_std);
        registry.add_metric(run_id, 0, "pose_re_deg_mean", summary.pose.re_deg_mean);
        registry.add_metric(run_id, 0, "pose_re_deg_std", summary.pose.re_deg_std);
      }
    }
    if (!sample_rows.empty()) {
      cv::Mat sheet;
      cv::vconcat(sample_rows, sheet);
      make_parent_dirs(req.samples_png);
      if (!cv::imwrite(req.samples_png, sheet)) throw RunError(req.samples_png + ": cannot write samples");
      registry.add_file_artifact(run_id, "depth_samples", req.samples_png);  // the report shows it
    }
  });
  return summary;
}

std::string format_eval_table(const EvalSummary& s) {
  std::string out;
  char line[256];
  std::snprintf(line, sizeof(line), "%-9s %-10s %-7s %8s %8s %8s %9s %7s %7s %7s\n", "predictor", "pixels", "scaling",
                "AbsRel", "SqRel", "RMSE", "RMSE log", "d<1.25", "d<1.25^2", "d<1.25^3");
  out += line;
  for (const EvalRow& r : s.rows) {
    const DepthErrors& e = r.errors;
    std::snprintf(line, sizeof(line), "%-9s %-10s %-7s %8.4f %8.4f %8.4f %9.4f %7.3f %8.3f %8.3f\n", r.predictor.c_str(),
                  r.split.c_str(), r.scaling.c_str(), e.abs_rel, e.sq_rel, e.rmse, e.rmse_log, e.a1, e.a2, e.a3);
    out += line;
  }
  std::snprintf(line, sizeof(line), "%lld frames; agent observation (100 x 100 uint8, metric scale) mean abs error %.2f\n",
                static_cast<long long>(s.frames), s.observation_mae);
  out += line;
  std::snprintf(line, sizeof(line),
                "within-frame spread of log depth (std, valid pixels): prediction %.4f, ground truth %.4f (ratio %.2f)\n",
                s.log_spread_prediction, s.log_spread_ground_truth,
                s.log_spread_ground_truth > 0 ? s.log_spread_prediction / s.log_spread_ground_truth : 0.0);
  out += line;
  if (s.pose.snippets > 0) {
    std::snprintf(line, sizeof(line),
                  "PoseNet over %lld %d-frame snippets, frames %d apart (test_pose.py): ATE %.4f +- %.4f m "
                  "(scale-aligned), rotation error %.3f +- %.3f deg\n",
                  static_cast<long long>(s.pose.snippets), s.pose.length, s.pose.stride, s.pose.ate_mean, s.pose.ate_std,
                  s.pose.re_deg_mean, s.pose.re_deg_std);
    out += line;
  }
  return out;
}

void run_predict(const PredictRequest& req) {
  auto model = DepthModel::load(req.model, req.device, 32, req.precision, req.graph);
  auto store = open_frame_store(req.data);
  if (fs::exists(req.out)) throw InputError(req.out + ": already exists; remove it first");
  PartialFile file(req.out);
  {
    h5::File out = h5::File::create(file.partial_path());
    h5::write_attr(out.id(), "format", std::string("dcuprl.depth_predictions"));
    h5::write_attr(out.id(), "version", int64_t{1});
    h5::write_attr(out.id(), "model", req.model);
    h5::write_attr(out.id(), "model_sha256", model->sha256());
    h5::write_attr(out.id(), "metric_scale", model->scale());
    h5::write_attr(out.id(), "scale_kind", model->scale_kind());
    h5::write_attr(out.id(), "source", req.data);
    int64_t total = 0;
    for (const auto& s : store->sequences()) total += s.frames;
    Progress progress("depth_train predict", static_cast<uint64_t>(total), "frames");
    for (size_t i = 0; i < store->sequences().size(); ++i) {
      const StoredSequence& s = store->sequences()[i];
      const int W = static_cast<int>(s.width), H = static_cast<int>(s.height);
      const size_t pixels = frame_pixels(s);
      std::vector<uint8_t> rgb(pixels * 3 * static_cast<size_t>(s.frames));
      std::vector<float> depth(pixels * static_cast<size_t>(s.frames));
      for (int64_t t = 0; t < s.frames; ++t) store->read_rgb(i, t, rgb.data() + static_cast<size_t>(t) * pixels * 3);
      model->predict(rgb.data(), s.frames, W, H, depth.data());
      h5::Handle g = h5::create_group(out.id(), s.name, req.out);
      const hsize_t T = static_cast<hsize_t>(s.frames);
      h5::write_dataset(g.id(), "depth", depth.data(), {T, static_cast<hsize_t>(H), static_cast<hsize_t>(W)},
                        {{1, static_cast<hsize_t>(H), static_cast<hsize_t>(W)}, 1, true}, req.out);
      progress.advance(static_cast<uint64_t>(s.frames));
    }
    progress.finish();
    out.close();
  }
  file.commit();
  Registry registry(req.registry_path);
  const int64_t run_id = registry.start_run("depth_predict", req.out, "{}", false);
  registry.add_input(run_id, registry.run_of_artifact(req.model), req.model, model->sha256());
  registry.finish_run(run_id, "finished");
}

}  // namespace dcuprl
